// Reading a recording's messages decoded into the generated message types, straight from the
// file without DDS: what replay tests feed to a component core.
//
//   auto reader = ascento::mcap::Reader::open("run.mcap");
//   std::size_t n = ascento::record::for_each<ascento::msg::StateEstimate>(
//       reader, "rt/state_estimate", [&](const ascento::msg::StateEstimate& s,
//                                         const ascento::mcap::MessageView& m) { ... });
//
// Messages come in log-time order (ties in file order). Uses Fast CDR (the generated types'
// own deserialisation), not DDS.
#pragma once

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "ascento/mcap/reader.hpp"
#include "ascento/msg/msg_traits.hpp"

namespace ascento::record {

// One message as the CDR payload a recording holds for it (encapsulation header first), with the
// generated code. `endianness`: Fast CDR's, little endian on every host here by default.
template <class T>
std::vector<std::byte> serialize_payload(const T& m, eprosima::fastcdr::Cdr::Endianness endianness =
                                                         eprosima::fastcdr::Cdr::DEFAULT_ENDIAN) {
  std::vector<char> buf(T::getMaxCdrSerializedSize() + 8);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr cdr(fb, endianness, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  m.serialize(cdr);
  const auto* p = reinterpret_cast<const std::byte*>(buf.data());
  return {p, p + cdr.getSerializedDataLength()};
}

// Deserialises one CDR payload (encapsulation header included) into `out` with the generated
// code. Throws std::runtime_error naming `what` if the payload is too short or not CDR.
template <class T>
void deserialize_payload(std::span<const std::byte> payload, T& out, const std::string& what = "") {
  if (payload.size() < 4 || payload[0] != std::byte{0} ||
      (payload[1] != std::byte{0} && payload[1] != std::byte{1})) {
    throw std::runtime_error(what + ": payload is not CDR (bad encapsulation header)");
  }
  // FastBuffer wants a mutable pointer but is only read here.
  eprosima::fastcdr::FastBuffer buffer(
      const_cast<char*>(reinterpret_cast<const char*>(payload.data())), payload.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.read_encapsulation();
    out.deserialize(cdr);
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    throw std::runtime_error(what + ": cannot deserialise as " + msg::PubSubTypeOf<T>::kIdlName +
                             ": " + e.what());
  }
}

// Calls fn(const T&, const mcap::MessageView&) for every message of `topic` (the channel topic,
// i.e. the DDS name such as "rt/state_estimate"), in log-time order, and returns how many.
// Throws std::invalid_argument if a channel of that topic carries another schema than T's IDL
// name, std::runtime_error (naming the topic and log time) if a payload does not deserialise.
template <class T, class Fn>
std::size_t for_each(const mcap::Reader& reader, const std::string& topic, Fn&& fn) {
  mcap::ReadFilter filter;
  filter.topics = {topic};
  auto it = reader.messages(filter);
  std::size_t n = 0;
  T sample{};
  while (const mcap::MessageView* m = it.next()) {
    if (m->schema && m->schema->name != msg::PubSubTypeOf<T>::kIdlName) {
      throw std::invalid_argument("topic '" + topic + "' carries " + m->schema->name + ", not " +
                                  msg::PubSubTypeOf<T>::kIdlName);
    }
    deserialize_payload(m->data, sample, topic + " at log time " + std::to_string(m->log_time_ns));
    fn(static_cast<const T&>(sample), *m);
    ++n;
  }
  return n;
}

}  // namespace ascento::record
