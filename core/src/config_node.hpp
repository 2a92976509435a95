#pragma once

// The node behind galileo::Config, shared by the tree code and the YAML reader.
#include "galileo/core/config.hpp"

namespace galileo {

struct Config::Node {
  Kind kind = Kind::kNull;
  std::string text;
  std::vector<std::pair<std::string, Config>> entries;
  std::vector<Config> items;
  SourceLocation where;
  SourceLocation key_where;  // position of the key when this node is a map entry
  mutable bool used = false;
  mutable std::vector<std::string> known;  // keys looked up in this map
  // Where the node hangs (Config::set, push_back, the YAML reader): its path is its
  // parent's and this key or index, worked out when asked (refresh_path). Re-pathing a
  // whole moved subtree on every set() was a tenth of writing each MPC cycle's problem.
  std::weak_ptr<Node> parent;
  std::string key;
  long index = -1;
  /// where.path from the parents' (a node without a living parent keeps its own).
  void refresh_path();
};

}  // namespace galileo
