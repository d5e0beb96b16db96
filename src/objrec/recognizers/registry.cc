#include "objrec/recognizers/registry.h"

#include <algorithm>
#include <charconv>

#include "objrec/core/error.h"

namespace objrec {

std::string RecognizerSpec::ToString() const {
  std::string text = name;
  char separator = ':';
  for (const auto& [key, value] : options) {
    text += separator + key + "=" + value;
    separator = ',';
  }
  return text;
}

RecognizerSpec ParseRecognizerSpec(const std::string& text,
                                   const std::string& kind) {
  RecognizerSpec spec;
  const size_t colon = text.find(':');
  spec.name = text.substr(0, colon);
  if (spec.name.empty()) throw Error(kind + " spec '" + text + "' has no name");
  if (colon == std::string::npos) return spec;
  std::string rest = text.substr(colon + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    const size_t comma = rest.find(',', start);
    const std::string item =
        rest.substr(start, comma == std::string::npos ? comma : comma - start);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error(kind + " spec '" + text + "': expected key=value, got '" +
                  item + "'");
    const std::string key = item.substr(0, eq);
    if (!spec.options.emplace(key, item.substr(eq + 1)).second)
      throw Error(kind + " spec '" + text + "': key '" + key +
                  "' is given twice");
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return spec;
}

OptionReader::OptionReader(std::string recognizer, RecognizerOptionMap options)
    : recognizer_(std::move(recognizer)), options_(std::move(options)) {}

const std::string* OptionReader::Take(const std::string& key) {
  known_.push_back(key);
  auto it = options_.find(key);
  return it == options_.end() ? nullptr : &it->second;
}

namespace {

template <typename T>
void ParseNumber(const std::string& recognizer, const std::string& key,
                 const std::string& text, T& value) {
  T parsed{};
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, parsed);
  if (ec != std::errc() || ptr != end)
    throw Error(recognizer + ": option " + key + " expects a number, got '" +
                text + "'");
  value = parsed;
}

}  // namespace

void OptionReader::Read(const std::string& key, int& value) {
  if (const std::string* text = Take(key))
    ParseNumber(recognizer_, key, *text, value);
}
void OptionReader::Read(const std::string& key, uint64_t& value) {
  if (const std::string* text = Take(key))
    ParseNumber(recognizer_, key, *text, value);
}
void OptionReader::Read(const std::string& key, double& value) {
  if (const std::string* text = Take(key))
    ParseNumber(recognizer_, key, *text, value);
}
void OptionReader::Read(const std::string& key, bool& value) {
  const std::string* text = Take(key);
  if (!text) return;
  if (*text == "true" || *text == "1" || *text == "on") {
    value = true;
  } else if (*text == "false" || *text == "0" || *text == "off") {
    value = false;
  } else {
    throw Error(recognizer_ + ": option " + key +
                " expects true or false, got '" + *text + "'");
  }
}
void OptionReader::Read(const std::string& key, std::string& value) {
  if (const std::string* text = Take(key)) value = *text;
}

void OptionReader::ThrowBadChoice(const std::string& key,
                                  const std::string& text,
                                  const std::vector<std::string>& names) const {
  std::string list;
  for (size_t i = 0; i < names.size(); ++i)
    list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  throw Error(recognizer_ + ": option " + key + " must be " + list + ", got '" +
              text + "'");
}

void OptionReader::Finish() const {
  for (const auto& [key, value] : options_) {
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    std::string valid;
    for (const auto& k : known_) valid += (valid.empty() ? "" : ", ") + k;
    throw Error(recognizer_ + ": unknown option '" + key +
                "' (valid: " + (valid.empty() ? "none" : valid) + ")");
  }
}

void RecognizerRegistry::Register(const std::string& name,
                                  const std::string& description,
                                  Factory factory) {
  if (entries_.count(name))
    throw Error("recognizer '" + name + "' is registered twice");
  entries_[name] = {description, std::move(factory)};
}

std::unique_ptr<Recognizer> RecognizerRegistry::Create(
    const RecognizerSpec& spec) const {
  auto it = entries_.find(spec.name);
  if (it == entries_.end()) {
    std::string known;
    for (const auto& [name, entry] : entries_)
      known += (known.empty() ? "" : ", ") + name;
    throw Error("unknown recognizer '" + spec.name + "' (valid: " + known +
                ")");
  }
  return it->second.factory(spec.options);
}

std::unique_ptr<Recognizer> RecognizerRegistry::Create(
    const std::string& spec_text) const {
  return Create(ParseRecognizerSpec(spec_text));
}

std::vector<std::string> RecognizerRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, entry] : entries_) names.push_back(name);
  return names;
}

const std::string& RecognizerRegistry::Description(
    const std::string& name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) throw Error("unknown recognizer '" + name + "'");
  return it->second.description;
}

}  // namespace objrec
