#include "avt/config/document.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "avt/base/input_file.h"

namespace avt::config {

namespace {

std::string TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

// The nesting a document may have before toml++ parses it (its parser recurses once per level: 50 000
// levels overflow the stack). Counts, outside strings and comments, the open brackets of arrays and
// inline tables, and the dots of one dotted key. Returns the line of the first excess, or 0.
int ExcessNesting(std::string_view text, int max_depth, int* depth_found) {
  int depth = 0, dots = 0, line = 1;
  bool in_value = false;  // after '=' on this line (dots in numbers are not key dots)
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      dots = 0;
      if (depth == 0) in_value = false;
      continue;
    }
    if (c == '#') {  // a comment to the end of the line
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      continue;
    }
    if (c == '"' || c == '\'') {  // a string: basic (escapes) or literal, single- or multi-line
      const bool multi = i + 2 < text.size() && text[i + 1] == c && text[i + 2] == c;
      const size_t open = multi ? 3 : 1;
      i += open;
      for (; i < text.size(); ++i) {
        if (text[i] == '\n') ++line;
        if (c == '"' && text[i] == '\\') {
          ++i;
          continue;
        }
        if (text[i] == c && (!multi || (i + 2 < text.size() && text[i + 1] == c && text[i + 2] == c))) {
          if (multi) i += 2;
          break;
        }
      }
      continue;
    }
    if (c == '=') {
      in_value = true;
      dots = 0;
    } else if (c == ',' || c == '{') {
      dots = 0;
      if (c == '{') in_value = false;  // keys of an inline table follow
    }
    if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        *depth_found = depth;
        return line;
      }
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
      if (c == '}') in_value = true;
    } else if (c == '.' && !in_value) {
      if (++dots > max_depth) {
        *depth_found = dots;
        return line;
      }
    }
  }
  return 0;
}

}  // namespace

bool ExactNumber(const toml::node& node, double* value) {
  if (const auto* f = node.as_floating_point()) {
    *value = f->get();
    return true;
  }
  if (const auto* i = node.as_integer()) {
    constexpr int64_t kExact = int64_t{1} << 53;
    if (i->get() > kExact || i->get() < -kExact) return false;
    *value = static_cast<double>(i->get());
    return true;
  }
  return false;
}

std::unique_ptr<Document> Document::ParseFile(const std::filesystem::path& file) {
  const std::string text = ReadInputFile(file, kConfigInput);
  auto base = file.parent_path();
  return ParseString(text, file.string(), base.empty() ? "." : base);
}

std::unique_ptr<Document> Document::ParseString(std::string_view text, std::string source_name,
                                                std::filesystem::path base_dir) {
  std::unique_ptr<Document> doc(new Document());
  doc->file_ = std::move(source_name);
  doc->base_dir_ = base_dir.empty() ? std::filesystem::path(".") : std::move(base_dir);
  int depth = 0;
  if (const int line = ExcessNesting(text, kMaxNesting, &depth)) {
    throw ConfigError(doc->file_, "", "nested deeper than " + std::to_string(kMaxNesting) +
                                          " levels (arrays, inline tables or a dotted key)", line);
  }
  try {
    doc->table_ = toml::parse(text, doc->file_);
  } catch (const toml::parse_error& e) {
    throw ConfigError(doc->file_, "", std::string(e.description()),
                      static_cast<int>(e.source().begin.line));
  }
  return doc;
}

void Document::CheckTable(const toml::table& table, const std::string& prefix) const {
  // toml++ iterates keys in sorted order; report the first unknown key by line instead.
  const toml::key* first_key = nullptr;
  std::string first_path;
  for (const auto& [key, node] : table) {
    std::string path = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (!read_keys_.count(path)) {
      if (!first_key || key.source().begin.line < first_key->source().begin.line) {
        first_key = &key;
        first_path = path;
      }
      continue;
    }
    if (opaque_keys_.count(path)) continue;
    if (const auto* child = node.as_table()) CheckTable(*child, path);
    if (const auto* array = node.as_array()) {
      for (size_t i = 0; i < array->size(); ++i) {
        if (const auto* element = array->get(i)->as_table()) CheckTable(*element, path + "[" + std::to_string(i) + "]");
      }
    }
  }
  if (first_key) {
    throw ConfigError(file_, first_path, "unknown key (misspelt, or not valid here)",
                      static_cast<int>(first_key->source().begin.line));
  }
}

void Document::RejectUnknownKeys() const { CheckTable(table_, ""); }

void Document::RejectUnknownKeysIn(std::string_view key) const {
  if (const auto* table = table_.get_as<toml::table>(key)) CheckTable(*table, std::string(key));
}

OpaqueTable Document::AsOpaqueTable(std::string_view except) const {
  auto table = std::make_shared<toml::table>(table_);
  if (!except.empty()) table->erase(except);
  OpaqueTable out{file_, "", table, {}};
  for (const auto& [k, v] : table_) {  // from the original: a copied table forgets its lines
    if (k.str() != except) out.lines[std::string(k.str())] = static_cast<int>(k.source().begin.line);
  }
  return out;
}

const std::string& Table::file() const { return doc_->file_; }

std::string Table::KeyPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

int Table::LineOf(std::string_view key) const {
  if (const toml::node* node = table_->get(key)) return static_cast<int>(node->source().begin.line);
  return static_cast<int>(table_->source().begin.line);
}

void Table::Fail(std::string_view key, const std::string& reason) const {
  throw ConfigError(doc_->file_, KeyPath(key), reason, LineOf(key));
}

bool Table::Has(std::string_view key) const { return table_->contains(key); }

const toml::node* Table::Find(std::string_view key) const {
  const toml::node* node = table_->get(key);
  if (node) doc_->read_keys_.insert(KeyPath(key));
  return node;
}

const toml::node& Table::Require(std::string_view key) const {
  const toml::node* node = Find(key);
  if (!node) Fail(key, "required key is missing");
  return *node;
}

std::string Table::RequireString(std::string_view key) const {
  const toml::node& node = Require(key);
  if (!node.is_string()) Fail(key, "expected a string, found " + TypeName(node));
  return std::string(*node.value<std::string_view>());
}

double Table::RequireDouble(std::string_view key) const {
  const toml::node& node = Require(key);
  if (!node.is_number()) Fail(key, "expected a number, found " + TypeName(node));
  double value = 0.0;
  if (!ExactNumber(node, &value)) Fail(key, "an integer beyond +-2^53 is not exact as a number");
  if (!std::isfinite(value)) Fail(key, "must be a finite number");
  return value;
}

int64_t Table::RequireInt(std::string_view key) const {
  const toml::node& node = Require(key);
  if (!node.is_integer()) Fail(key, "expected an integer, found " + TypeName(node));
  return *node.value<int64_t>();
}

bool Table::RequireBool(std::string_view key) const {
  const toml::node& node = Require(key);
  if (!node.is_boolean()) Fail(key, "expected true or false, found " + TypeName(node));
  return *node.value<bool>();
}

std::vector<double> Table::RequireNumbers(std::string_view key) const {
  const toml::node& node = Require(key);
  const toml::array* array = node.as_array();
  if (!array) Fail(key, "expected an array of numbers, found " + TypeName(node));
  std::vector<double> out;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    if (!element.is_number()) Fail(key, "element " + std::to_string(i) + " is not a number");
    double value = 0.0;
    if (!ExactNumber(element, &value)) Fail(key, "element " + std::to_string(i) + ": an integer beyond +-2^53 is not exact");
    out.push_back(value);
    if (!std::isfinite(out.back())) Fail(key, "element " + std::to_string(i) + " is not finite");
  }
  return out;
}

std::vector<std::string> Table::GetStrings(std::string_view key, std::vector<std::string> fallback) const {
  if (!Has(key)) return fallback;
  const toml::node& node = Require(key);
  const toml::array* array = node.as_array();
  if (!array) Fail(key, "expected an array of strings, found " + TypeName(node));
  std::vector<std::string> out;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    if (!element.is_string()) Fail(key, "element " + std::to_string(i) + " is not a string");
    out.push_back(*element.value<std::string>());
  }
  return out;
}

std::array<double, 3> Table::RequireVec3(std::string_view key) const {
  const std::vector<double> values = RequireNumbers(key);
  if (values.size() != 3) Fail(key, "expected an array of 3 numbers");
  return {values[0], values[1], values[2]};
}

std::string Table::GetString(std::string_view key, std::string fallback) const {
  return Has(key) ? RequireString(key) : fallback;
}
double Table::GetDouble(std::string_view key, double fallback) const {
  return Has(key) ? RequireDouble(key) : fallback;
}
int64_t Table::GetInt(std::string_view key, int64_t fallback) const {
  return Has(key) ? RequireInt(key) : fallback;
}
bool Table::GetBool(std::string_view key, bool fallback) const {
  return Has(key) ? RequireBool(key) : fallback;
}
std::array<double, 3> Table::GetVec3(std::string_view key, std::array<double, 3> fallback) const {
  return Has(key) ? RequireVec3(key) : fallback;
}

std::filesystem::path Table::RequirePath(std::string_view key) const {
  std::filesystem::path path = RequireString(key);
  if (path.is_relative()) path = doc_->base_dir_ / path;
  path = path.lexically_normal();
  if (path.native().find('\0') != std::string::npos) Fail(key, "the path contains a NUL character");
  return path;
}

std::filesystem::path Table::RequireExistingPath(std::string_view key) const {
  const std::filesystem::path path = RequirePath(key);
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) Fail(key, "no such file: " + path.string());
  if (!std::filesystem::is_regular_file(status)) {
    Fail(key, std::string("not a regular file (") + (std::filesystem::is_directory(status) ? "a folder" : "a device, FIFO or socket") +
                  "): " + path.string());
  }
  return path;
}

std::filesystem::path Table::RequireExistingFolder(std::string_view key) const {
  const std::filesystem::path path = RequirePath(key);
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec)) Fail(key, "no such folder: " + path.string());
  return path;
}

Table Table::RequireTable(std::string_view key) const {
  const toml::node& node = Require(key);
  const toml::table* table = node.as_table();
  if (!table) Fail(key, "expected a table, found " + TypeName(node));
  return Table(doc_, table, KeyPath(key));
}

std::vector<Table> Table::ArrayOfTables(std::string_view key) const {
  std::vector<Table> out;
  const toml::node* node = Find(key);
  if (!node) return out;
  const toml::array* array = node->as_array();
  if (!array || !array->is_array_of_tables()) Fail(key, "expected an array of tables ([[" + KeyPath(key) + "]])");
  for (size_t i = 0; i < array->size(); ++i) {
    out.push_back(Table(doc_, array->get(i)->as_table(), KeyPath(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::vector<std::string> Table::TableKeys() const {
  std::vector<std::pair<uint32_t, std::string>> keys;
  for (const auto& [key, node] : *table_) {
    if (node.is_table()) keys.emplace_back(key.source().begin.line, std::string(key.str()));
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::string> out;
  for (auto& entry : keys) out.push_back(std::move(entry.second));
  return out;
}

std::vector<std::string> Table::Keys() const {
  std::vector<std::pair<uint32_t, std::string>> keys;
  for (const auto& [key, node] : *table_) keys.emplace_back(key.source().begin.line, std::string(key.str()));
  std::sort(keys.begin(), keys.end());
  std::vector<std::string> out;
  for (auto& entry : keys) out.push_back(std::move(entry.second));
  return out;
}

OpaqueTable Table::TakeOpaqueTable(std::string_view key) const {
  OpaqueTable out{doc_->file_, KeyPath(key), std::make_shared<const toml::table>(), {}};
  const toml::node* node = Find(key);
  if (!node) return out;
  const toml::table* table = node->as_table();
  if (!table) Fail(key, "expected a table, found " + TypeName(*node));
  out.table = std::make_shared<const toml::table>(*table);
  for (const auto& [k, v] : *table) out.lines[std::string(k.str())] = static_cast<int>(k.source().begin.line);
  doc_->opaque_keys_.insert(KeyPath(key));
  return out;
}

std::optional<Table> Table::OptionalTable(std::string_view key) const {
  if (!Has(key)) return std::nullopt;
  return RequireTable(key);
}

}  // namespace avt::config
