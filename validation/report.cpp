#include "validation/report.hpp"

#include <cmath>

#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"

namespace tangle::validation {

std::string percent(double relative) { return std::isfinite(relative) ? format("%.3g %%", 100 * relative) : "-"; }

std::string seconds(double s) { return format("%.3g", s); }

void Report::heading(int level, const std::string& text) { body_ += "\n" + std::string(level, '#') + " " + text + "\n\n"; }

void Report::paragraph(const std::string& text) { body_ += text + "\n\n"; }

void Report::table(const std::vector<std::string>& headers, const std::vector<std::vector<std::string>>& rows) {
  auto line = [](const std::vector<std::string>& cells) {
    std::string s = "|";
    for (std::string c : cells) {
      for (std::size_t p = c.find('|'); p != std::string::npos; p = c.find('|', p + 2)) c.replace(p, 1, "\\|");
      s += " " + c + " |";
    }
    return s + "\n";
  };
  body_ += line(headers);
  body_ += line(std::vector<std::string>(headers.size(), "---"));
  for (const auto& row : rows) {
    TANGLE_CHECK(row.size() == headers.size(), "report table row width differs from its header");
    body_ += line(row);
  }
  body_ += "\n";
}

void Report::image(const std::string& png, const std::string& caption, const std::string& problem) {
  if (problem.empty())
    body_ += "![" + caption + "](" + png + ")\n\n";
  else
    body_ += "(plot " + png + " not drawn: " + problem + ")\n\n";
}

bool Report::check(bool passed, const std::string& what) {
  checks_.push_back({passed, what});
  body_ += std::string(passed ? "- **pass**: " : "- **FAIL**: ") + what + "\n\n";
  return passed;
}

int Report::failed_checks() const {
  int n = 0;
  for (const Check& c : checks_) n += !c.passed;
  return n;
}

std::string Report::failures() const {
  std::string s;
  for (const Check& c : checks_)
    if (!c.passed) s += c.what + "\n";
  return s;
}

std::string Report::markdown(const std::string& title, const std::string& preamble) const {
  std::string s = "# " + title + "\n\n" + preamble + "\n\n";
  s += format("**Checks: %d of %d passed.**", checks() - failed_checks(), checks());
  if (failed_checks() > 0) {
    s += " Failed:\n\n";
    for (const Check& c : checks_)
      if (!c.passed) s += "- " + c.what + "\n";
  }
  return s + "\n" + body_;
}

void Report::write(const std::string& title, const std::string& preamble) const {
  write_file_atomically(out_dir_ + "/report.md", markdown(title, preamble));
}

}  // namespace tangle::validation
