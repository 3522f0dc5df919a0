// Seeded mutations of every shipped scene, each checked by the `tangle check` process: whatever
// the mutation (a number at an extreme, a line lost, doubled or swapped, a byte changed, the
// file cut short), the process ends by itself within its time limit, with exit 0 (a scene that
// is still valid) or 2 (refused), and a refusal is one "tangle: error:" message that names no
// source file of the program (an internal check a user can reach is a missing input check).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "src/io/process.hpp"
#include "tests/file_text.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;
using test::read_text;

std::vector<fs::path> shipped_scenes() {
  std::vector<fs::path> scenes;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(TANGLE_SOURCE_DIR) / "configs"))
    if (e.path().extension() == ".toml") scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  return scenes;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

/// The positions and lengths of the number literals of a text.
std::vector<std::pair<std::size_t, std::size_t>> numbers_in(const std::string& text) {
  std::vector<std::pair<std::size_t, std::size_t>> found;
  for (std::size_t i = 0; i < text.size();) {
    const bool starts = std::isdigit(static_cast<unsigned char>(text[i])) &&
                        (i == 0 || !std::isalnum(static_cast<unsigned char>(text[i - 1])));
    if (!starts) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '.' ||
                               ((text[j] == '-' || text[j] == '+') && (text[j - 1] == 'e' || text[j - 1] == 'E'))))
      ++j;
    found.push_back({i, j - i});
    i = j;
  }
  return found;
}

/// One seeded mutation of a scene text.
std::string mutated(const std::string& text, std::mt19937& rng) {
  static const char* kExtremes[] = {"nan", "inf", "-inf", "1e308", "-1e308", "1e-308", "5e-324", "0", "-0.0",
                                    "-1", "99999999999999999999", "1e9", "\"text\"", "[1.0, 2.0]", "true", "0x7f"};
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  std::vector<std::string> lines = lines_of(text);
  switch (pick(7)) {
    case 0: {  // a number at an extreme
      const auto numbers = numbers_in(text);
      if (numbers.empty()) return text;
      const auto [at, length] = numbers[pick(numbers.size())];
      return text.substr(0, at) + kExtremes[pick(std::size(kExtremes))] + text.substr(at + length);
    }
    case 1:  // a line lost
      if (!lines.empty()) lines.erase(lines.begin() + static_cast<long>(pick(lines.size())));
      return joined(lines);
    case 2:  // a line doubled
      if (!lines.empty()) {
        const std::size_t k = pick(lines.size());
        lines.insert(lines.begin() + static_cast<long>(k), lines[k]);
      }
      return joined(lines);
    case 3:  // two lines swapped
      if (lines.size() > 1) std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
      return joined(lines);
    case 4: {  // a byte changed
      if (text.empty()) return text;
      std::string t = text;
      t[pick(t.size())] = static_cast<char>(1 + pick(255));
      return t;
    }
    case 5:  // the file cut short
      return text.substr(0, pick(text.size() + 1));
    default: {  // a section of another scene's kind appended
      static const char* kSections[] = {"\n[pair_test]\nshape = \"staple\"\n", "\n[bundle_test]\n",
                                        "\n[[rods]]\nname = \"r\"\nx = 0.0\ny = 0.0\n",
                                        "\n[[walls]]\nname = \"w\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n",
                                        "\n[[groups]]\nname = \"g\"\nmotion = \"clamp\"\n"};
      return text + kSections[pick(std::size(kSections))];
    }
  }
}

/// Checks `count` mutants (one to three mutations each) of every shipped scene.
void check_mutants(int count, unsigned seed) {
  const fs::path dir = fs::temp_directory_path() / ("tangle_fuzz_" + std::to_string(seed));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<fs::path> scenes = shipped_scenes();
  ASSERT_GE(scenes.size(), 4u);
  std::mt19937 rng(seed);
  int refused = 0;
  for (int n = 0; n < count; ++n) {
    const fs::path& original = scenes[static_cast<std::size_t>(n) % scenes.size()];
    std::string text = read_text(original.string());
    const int mutations = 1 + static_cast<int>(rng() % 3);
    for (int m = 0; m < mutations; ++m) text = mutated(text, rng);
    const fs::path scene = dir / ("mutant_" + std::to_string(n) + ".toml");
    std::ofstream(scene, std::ios::binary) << text;
    const std::string console = (dir / "console.txt").string();
    const ProcessEnd end =
        wait_process(start_process({TANGLE_EXECUTABLE, "check", scene.string()}, console), 60.0);
    const std::string out = read_text(console);
    SCOPED_TRACE("mutant " + std::to_string(n) + " of " + original.filename().string() + " (seed " +
                 std::to_string(seed) + "), kept in " + scene.string());
    ASSERT_FALSE(end.timed_out) << "no end within 60 s";
    ASSERT_TRUE(end.exit_code == 0 || end.exit_code == 2) << "exit " << end.exit_code << ":\n" << out;
    if (end.exit_code == 2) {
      ++refused;
      EXPECT_NE(out.find("tangle: error: "), std::string::npos) << out;
      EXPECT_EQ(out.find(".cpp:"), std::string::npos) << "an internal check reached:\n" << out;
      EXPECT_EQ(out.find(".hpp:"), std::string::npos) << "an internal check reached:\n" << out;
    }
    fs::remove(scene);
  }
  EXPECT_GT(refused, count / 4) << "the mutations should mostly break the scenes";
  fs::remove_all(dir);
}

TEST(SceneFuzz, MutantsOfTheShippedScenesEndCleanly) { check_mutants(200, 1); }

TEST(LongSceneFuzz, ThousandsOfMutantsOfTheShippedScenesEndCleanly) { check_mutants(4000, 2); }

}  // namespace
}  // namespace tangle
