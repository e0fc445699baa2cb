// Node types known to a process. Each node type registers itself (ASCENTO_REGISTER_NODE) with
// two steps, so that every parameter of every node of a process is read and validated before
// the DDS participant and its threads exist:
//   1. load:   static Params load_params(const params::Tree&, const std::string& name)
//   2. create: NodeClass(Context&, std::string name, const Params&)
#pragma once

#include <any>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ascento/framework/node.hpp"
#include "ascento/framework/params.hpp"

namespace ascento::fw {

struct NodeType {
  std::string type;
  std::string summary;
  std::function<std::any(const params::Tree&, const std::string& name)> load;
  std::function<std::unique_ptr<Node>(Context&, const std::string& name, const std::any&)> create;
};

class NodeRegistry {
 public:
  static void add(NodeType t);
  static const NodeType* find(const std::string& type);
  static std::vector<const NodeType*> all();
};

template <class N>
struct NodeRegistration {
  NodeRegistration(const char* type, const char* summary) {
    NodeRegistry::add(NodeType{
        type, summary,
        [](const params::Tree& tree, const std::string& name) -> std::any {
          return N::load_params(tree, name);
        },
        [](Context& ctx, const std::string& name, const std::any& p) -> std::unique_ptr<Node> {
          return std::make_unique<N>(ctx, name, std::any_cast<const typename N::Params&>(p));
        }});
  }
};

}  // namespace ascento::fw

// In the node's source file: ASCENTO_REGISTER_NODE(LqrNode, "lqr", "gain-scheduled LQR")
#define ASCENTO_REGISTER_NODE(CLASS, TYPE, SUMMARY) \
  static const ::ascento::fw::NodeRegistration<CLASS> ascento_registration_##CLASS(TYPE, SUMMARY)
