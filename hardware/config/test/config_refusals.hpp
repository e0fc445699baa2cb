// For the drivers' loader tests: what a loader throws for a YAML text, and a table of texts with
// the exact "file:line: section.key: reason" each must be refused with.
#pragma once

#include <gtest/gtest.h>

#include <ascento/framework/params.hpp>

#include <initializer_list>
#include <string>

namespace ascento::hardware::loader_test {

// What `load(section)` throws for section `section` of `yaml` read as file `file` ("" if it
// loads).
template <class Load>
std::string load_error(Load load, const std::string& yaml, const char* file, const char* section) {
  try {
    load(params::Tree::from_string(yaml, file).section(section));
  } catch (const params::ConfigError& e) {
    return e.what();
  }
  return "";
}

struct Refusal {
  std::string yaml;
  std::string error;  // what() in full; "" for a text that must load
};

template <class Load>
void expect_refusals(Load load, const char* file, const char* section,
                     std::initializer_list<Refusal> refusals) {
  for (const Refusal& r : refusals) {
    EXPECT_EQ(load_error(load, r.yaml, file, section), r.error) << r.yaml;
  }
}

}  // namespace ascento::hardware::loader_test
