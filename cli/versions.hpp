#pragma once
#include <string>

namespace tangle {
/// One line per numerical library tangle is linked with, as reported by the library itself.
std::string dependency_versions();
}  // namespace tangle
