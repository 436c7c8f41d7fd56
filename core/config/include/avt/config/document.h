// Strict reading of TOML configuration files.
//
// A Document remembers which keys were read. After a schema has read what it knows, calling
// Document::RejectUnknownKeys() reports the first key nobody read — a misspelt key, a section of a
// newer version — as a ConfigError naming the file, the line and the dotted key. Every accessor
// that fails (missing key, wrong type, non-finite number, wrong array length) throws a ConfigError
// of the same shape.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "avt/base/error.h"

namespace avt::config {

class Document;

// A TOML number as a double: floats as they are, integers only within +-2^53 (where the double is
// exact; beyond, toml++ refuses the conversion). False for anything else.
bool ExactNumber(const toml::node& node, double* value);

// A table handed, unread, to someone else who checks its keys (a plugin's parameters). It keeps
// the file name and the source lines of its keys for error messages.
struct OpaqueTable {
  std::string file;
  std::string path;  // dotted key path of the table in its file
  std::shared_ptr<const toml::table> table;
  std::map<std::string, int> lines;  // line of each key (a copied toml table forgets them)
};

// One table of a Document. Cheap to copy; valid while its Document lives.
class Table {
 public:
  // The dotted path of this table ("" for the root), e.g. "robot" or "workpiece.pose".
  const std::string& path() const { return path_; }
  const std::string& file() const;

  bool Has(std::string_view key) const;

  std::string RequireString(std::string_view key) const;
  double RequireDouble(std::string_view key) const;  // integers are accepted as numbers
  int64_t RequireInt(std::string_view key) const;
  bool RequireBool(std::string_view key) const;
  std::array<double, 3> RequireVec3(std::string_view key) const;
  std::vector<double> RequireNumbers(std::string_view key) const;  // an array of finite numbers
  std::vector<std::string> GetStrings(std::string_view key, std::vector<std::string> fallback) const;

  std::string GetString(std::string_view key, std::string fallback) const;
  double GetDouble(std::string_view key, double fallback) const;
  int64_t GetInt(std::string_view key, int64_t fallback) const;
  bool GetBool(std::string_view key, bool fallback) const;
  std::array<double, 3> GetVec3(std::string_view key, std::array<double, 3> fallback) const;

  // A string value as a path: relative ones against the file's folder, normalised, no NUL; it
  // need not exist (yet).
  std::filesystem::path RequirePath(std::string_view key) const;
  // A path value, resolved relative to the folder of the file it was written in; it must exist.
  std::filesystem::path RequireExistingPath(std::string_view key) const;
  // The same for a folder.
  std::filesystem::path RequireExistingFolder(std::string_view key) const;

  Table RequireTable(std::string_view key) const;
  std::optional<Table> OptionalTable(std::string_view key) const;
  // An array of tables ([[key]] in TOML), each element a Table with path "key[i]"; empty when
  // the key is absent.
  std::vector<Table> ArrayOfTables(std::string_view key) const;
  // The keys of this table that are tables, in file order.
  std::vector<std::string> TableKeys() const;
  // Every key of this table, in file order.
  std::vector<std::string> Keys() const;
  // A copy of the table at `key` (empty when absent), whose keys this document no longer checks.
  OpaqueTable TakeOpaqueTable(std::string_view key) const;
  // Line of `key` (of this table itself when absent).
  int LineOf(std::string_view key) const;

  // Throws a ConfigError for `key` of this table, with the key's line where it exists.
  [[noreturn]] void Fail(std::string_view key, const std::string& reason) const;

 private:
  friend class Document;
  Table(const Document* doc, const toml::table* table, std::string path)
      : doc_(doc), table_(table), path_(std::move(path)) {}
  const toml::node* Find(std::string_view key) const;  // marks the key read
  const toml::node& Require(std::string_view key) const;
  std::string KeyPath(std::string_view key) const;

  const Document* doc_;
  const toml::table* table_;
  std::string path_;
};

class Document {
 public:
  // Arrays, inline tables and dotted keys nest at most this deep (a parser's stack is finite).
  static constexpr int kMaxNesting = 64;
  // Parses `file` (a regular file of at most 4 MiB: avt/base/input_file.h); a missing file, a
  // device, a folder, a file too large, nesting beyond kMaxNesting or a TOML syntax error throws a
  // ConfigError with the line.
  static std::unique_ptr<Document> ParseFile(const std::filesystem::path& file);
  // Parses text that came from somewhere other than a file; `source_name` names it in errors.
  static std::unique_ptr<Document> ParseString(std::string_view text, std::string source_name,
                                               std::filesystem::path base_dir = {});

  Table root() const { return Table(this, &table_, ""); }
  const std::string& file() const { return file_; }
  const std::filesystem::path& base_dir() const { return base_dir_; }

  // The whole document as an opaque table (a file that is nothing but a plugin's parameters).
  OpaqueTable AsOpaqueTable(std::string_view except = {}) const;  // except: a top-level key left out

  // Throws a ConfigError for the first key (in file order) that no accessor read.
  void RejectUnknownKeys() const;
  // The same within the top-level table `key` only (absent: nothing to check).
  void RejectUnknownKeysIn(std::string_view key) const;

 private:
  friend class Table;
  Document() = default;
  void CheckTable(const toml::table& table, const std::string& prefix) const;

  toml::table table_;
  std::string file_;
  std::filesystem::path base_dir_;
  mutable std::set<std::string, std::less<>> read_keys_;
  mutable std::set<std::string, std::less<>> opaque_keys_;
};

}  // namespace avt::config
