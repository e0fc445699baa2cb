#include "ascento/framework/registry.hpp"

#include <algorithm>
#include <stdexcept>

namespace ascento::fw {
namespace {
std::vector<NodeType>& types() {
  static std::vector<NodeType> t;  // filled by static registrations before main()
  return t;
}
}  // namespace

void NodeRegistry::add(NodeType t) {
  for (const auto& e : types()) {
    if (e.type == t.type) throw std::logic_error("node type registered twice: " + t.type);
  }
  types().push_back(std::move(t));
}

const NodeType* NodeRegistry::find(const std::string& type) {
  for (const auto& e : types()) {
    if (e.type == type) return &e;
  }
  return nullptr;
}

std::vector<const NodeType*> NodeRegistry::all() {
  std::vector<const NodeType*> out;
  for (const auto& e : types()) out.push_back(&e);
  std::sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->type < b->type; });
  return out;
}

}  // namespace ascento::fw
