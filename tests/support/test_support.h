// Helpers shared by the tests.
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <string>
#include <vector>

#include "avt/alloc_counter.h"

namespace avt::test {

// The seed for any random generator in a test (AVT_TEST_SEED, default 1).
unsigned Seed();

inline std::filesystem::path SourceDir() { return AVT_SOURCE_DIR; }

// A whole file as bytes (empty when it cannot be read).
inline std::string ReadFileText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
inline std::filesystem::path TestDataDir() { return AVT_TEST_DATA_DIR; }
inline std::filesystem::path BinaryDir() { return AVT_BINARY_DIR; }

// The product's plugin files, as the build makes them.
inline std::filesystem::path TemplatePluginFile() { return BinaryDir() / "lib/avteleop/plugins/avt_template_robot.so"; }
inline std::filesystem::path ControllerPluginFile() {
  return BinaryDir() / "lib/avteleop/plugins/avt_controller_task_priority.so";
}

// The cells of one CSV line, an empty last cell included ("a,b," is three cells).
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  for (size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1) {
    cells.push_back(line.substr(start, comma - start));
  }
  cells.push_back(line.substr(start));
  return cells;
}

// One row of a CSV file with a header line, its cells found by column name: a test reads a log by
// what the columns are called (docs/CONFIG.md, "The run's log"), not by where they are.
class CsvRow {
 public:
  CsvRow(std::shared_ptr<const std::vector<std::string>> names, std::vector<std::string> cells)
      : names_(std::move(names)), cells_(std::move(cells)) {}
  // the cell of column `name`; throws std::out_of_range naming the column when there is none
  const std::string& operator[](std::string_view name) const { return cells_.at(Column(name)); }
  double Number(std::string_view name) const { return std::stod((*this)[name]); }
  size_t Column(std::string_view name) const {
    for (size_t i = 0; i < names_->size(); ++i) {
      if ((*names_)[i] == name) return i;
    }
    throw std::out_of_range("the log has no column '" + std::string(name) + "'");
  }
  // the cell `offset` columns after `name` (x -> y, z)
  const std::string& After(std::string_view name, size_t offset) const { return cells_.at(Column(name) + offset); }
  size_t size() const { return cells_.size(); }
  const std::vector<std::string>& names() const { return *names_; }

 private:
  std::shared_ptr<const std::vector<std::string>> names_;
  std::vector<std::string> cells_;
};

// The rows of a CSV log (the header line gives the names); every row must have as many cells as
// the header (else std::runtime_error naming the line).
inline std::vector<CsvRow> ReadCsvLog(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("empty log: " + file.string());
  auto names = std::make_shared<const std::vector<std::string>>(SplitCsvLine(line));
  std::vector<CsvRow> rows;
  for (size_t number = 2; std::getline(in, line); ++number) {
    if (!line.empty() && line[0] == '#') continue;  // a comment line (why a run ended early)
    std::vector<std::string> cells = SplitCsvLine(line);
    if (cells.size() != names->size()) {
      throw std::runtime_error(file.string() + ":" + std::to_string(number) + ": " + std::to_string(cells.size()) +
                               " cells, the header has " + std::to_string(names->size()));
    }
    rows.emplace_back(names, std::move(cells));
  }
  return rows;
}

// A fresh empty folder under the build tree for one test.
std::filesystem::path ScratchDir(const std::string& name);
// Defined (weak) in main.cpp; a binary overrides it to be skipped (exit 77) with the reason.
std::string SkipReason();

}  // namespace avt::test
