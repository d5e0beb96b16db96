#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "objrec/recognizers/recognizer.h"

namespace objrec {

// Options of one recognizer as text, e.g. {"h_bins": "30"}.
using RecognizerOptionMap = std::map<std::string, std::string>;

// A recognizer by name with its options: "hs_histogram:h_bins=30,s_bins=32".
struct RecognizerSpec {
  std::string name;
  RecognizerOptionMap options;
  // The spec as text, options in key order.
  std::string ToString() const;
};

// Parses NAME[:key=value,...]. Throws objrec::Error on malformed text and
// on a key given twice (h_bins=5,h_bins=6); the errors call the text a
// "<kind> spec" (the fusion's classifier specs have the same form).
RecognizerSpec ParseRecognizerSpec(const std::string& text,
                                   const std::string& kind = "recognizer");

// Reads typed values out of a RecognizerOptionMap for one recognizer's
// options struct; Finish() rejects keys nobody asked for, listing the valid
// ones. Errors name the recognizer and the key.
class OptionReader {
 public:
  OptionReader(std::string recognizer, RecognizerOptionMap options);
  void Read(const std::string& key, int& value);
  void Read(const std::string& key, double& value);
  void Read(const std::string& key, bool& value);
  void Read(const std::string& key, std::string& value);
  void Read(const std::string& key, uint64_t& value);
  // A value that names one of `choices` (text -> value); other text throws
  // objrec::Error "<recognizer>: option <key> must be a, b or c, got '...'".
  template <typename T>
  void ReadChoice(const std::string& key, T& value,
                  const std::vector<std::pair<std::string, T>>& choices) {
    const std::string* text = Take(key);
    if (!text) return;
    for (const auto& [name, choice] : choices)
      if (*text == name) {
        value = choice;
        return;
      }
    std::vector<std::string> names;
    for (const auto& choice : choices) names.push_back(choice.first);
    ThrowBadChoice(key, *text, names);
  }
  // Throws objrec::Error when a key was given that no Read() asked for.
  void Finish() const;

 private:
  const std::string* Take(const std::string& key);
  [[noreturn]] void ThrowBadChoice(const std::string& key,
                                   const std::string& text,
                                   const std::vector<std::string>& names) const;
  std::string recognizer_;
  RecognizerOptionMap options_;
  std::vector<std::string> known_;
};

// Creates recognizers by name. An object you build and pass around (there is
// no global registry); DefaultRecognizerRegistry() has every built-in one.
class RecognizerRegistry {
 public:
  using Factory =
      std::function<std::unique_ptr<Recognizer>(const RecognizerOptionMap&)>;

  // Registers `factory` under `name`; throws objrec::Error for a duplicate.
  void Register(const std::string& name, const std::string& description,
                Factory factory);

  // A new, untrained recognizer. Throws objrec::Error for an unknown name
  // (listing the known ones) or bad options.
  std::unique_ptr<Recognizer> Create(const RecognizerSpec& spec) const;
  std::unique_ptr<Recognizer> Create(const std::string& spec_text) const;

  std::vector<std::string> Names() const;
  const std::string& Description(const std::string& name) const;

 private:
  struct Entry {
    std::string description;
    Factory factory;
  };
  std::map<std::string, Entry> entries_;
};

// A registry with every recognizer objrec ships.
RecognizerRegistry DefaultRecognizerRegistry();

}  // namespace objrec
