// The table of protocols.
#include "protocols/protocol.hpp"

namespace tangle {

const Protocol& pair_test_protocol();    // pair_test.cpp
const Protocol& bundle_test_protocol();  // bundle_test.cpp
const Protocol& dynamics_protocol();     // dynamics.cpp

const std::vector<const Protocol*>& protocols() {
  static const std::vector<const Protocol*> table = {
      &pair_test_protocol(),
      &bundle_test_protocol(),
      &dynamics_protocol(),
  };
  return table;
}

const Protocol& protocol_of(const SceneSpec& scene) {
  const Protocol* found = nullptr;
  for (const Protocol* p : protocols()) {
    if (p->section().empty() || !scene.table(p->section())) continue;
    if (found)
      throw scene.error(p->section(), "a scene runs one protocol; it also has [" + found->section() + "]", "",
                        "(table)");
    found = p;
  }
  return found ? *found : *protocols().back();
}

}  // namespace tangle
