// The stack's message types (the IDL embedded in the build), one chosen by two input bytes.
#pragma once

#include <cstdint>
#include <iterator>

#include "ascento/record/raw_dds.hpp"
#include "fuzz_input.hpp"

namespace ascento::fuzz {

inline const record::TypeCatalog::Entry& take_type(Input& in) {
  const auto& entries = record::TypeCatalog::embedded().entries();
  auto it = entries.begin();
  std::advance(it, in.take<std::uint16_t>() % entries.size());
  return it->second;
}

}  // namespace ascento::fuzz
