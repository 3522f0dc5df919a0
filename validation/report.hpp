#pragma once
// The validation report: a Markdown document of sections, tables, plots and checks. Each
// check is a tolerance a study asserts; the report lists them all, and `tangle validate`
// exits 1 when one fails.
#include <string>
#include <vector>

#include "src/core/text.hpp"

namespace tangle::validation {

class Report {
 public:
  explicit Report(std::string out_dir) : out_dir_(std::move(out_dir)) {}

  void heading(int level, const std::string& text);
  void paragraph(const std::string& text);
  /// A Markdown table; every row has one cell per header.
  void table(const std::vector<std::string>& headers, const std::vector<std::vector<std::string>>& rows);
  /// A PNG under the report's folder (path relative to it); a plot that could not be drawn is
  /// named with the reason instead.
  void image(const std::string& relative_png, const std::string& caption, const std::string& problem);
  /// Records a check and writes it in place; returns whether it passed.
  bool check(bool passed, const std::string& what);

  int checks() const { return static_cast<int>(checks_.size()); }
  int failed_checks() const;
  /// The failed checks, one per line.
  std::string failures() const;
  const std::string& out_dir() const { return out_dir_; }

  /// The document, with a summary of the checks after `preamble`.
  std::string markdown(const std::string& title, const std::string& preamble) const;
  /// Writes it to OUT/report.md atomically.
  void write(const std::string& title, const std::string& preamble) const;

 private:
  struct Check {
    bool passed;
    std::string what;
  };
  std::string out_dir_;
  std::string body_;
  std::vector<Check> checks_;
};

/// A relative error as a percentage with 3 significant digits ("1.23 %"); "-" for NaN.
std::string percent(double relative);
/// Seconds with 3 significant digits ("12.3").
std::string seconds(double s);

}  // namespace tangle::validation
