// Lookups over the embedded IDL text (idl_info.hpp): which file defines a type, and that file with
// its includes flattened, as MCAP `omgidl` schema data wants it.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ascento::msg {

// The IDL file name (e.g. "sensors.idl") whose text defines `struct <Name>` for the fully
// qualified IDL type name `ascento::msg::Name`; nullopt if no file defines it.
std::optional<std::string> idl_file_defining(std::string_view qualified_type_name);

// The text of `file_name` with every `#include "x.idl"` replaced by x's flattened text (each file
// once, dependencies first). Throws std::invalid_argument naming a file that is not embedded.
std::string flattened_idl(std::string_view file_name);

// The ROS 2 style DDS type name fastddsgen's -typeros2 registers for an IDL type:
// "ascento::msg::Imu" -> "ascento::msg::dds_::Imu_".
std::string ros2_type_name(std::string_view qualified_type_name);

}  // namespace ascento::msg
