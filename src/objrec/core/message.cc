#include "objrec/core/message.h"

#include <cstdint>
#include <cstdio>

namespace objrec {
namespace {

// Appends the printable form of one whole word (no spaces) to `out`.
void AppendEscaped(std::string_view text, std::string& out) {
  size_t i = 0;
  while (i < text.size()) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte >= 0x80) {
      const size_t length = Utf8SequenceLength(text.substr(i));
      if (length > 0) {
        out.append(text.substr(i, length));
        i += length;
        continue;
      }
    }
    ++i;
    switch (byte) {
      case '\n':
        out += "\\n";
        continue;
      case '\r':
        out += "\\r";
        continue;
      case '\t':
        out += "\\t";
        continue;
      case '\0':
        out += "\\0";
        continue;
      default:
        break;
    }
    if (byte < 0x20 || byte >= 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02X", byte);
      out += escaped;
    } else {
      out += static_cast<char>(byte);
    }
  }
}

// Moves `at` back to the start of the UTF-8 character it is in.
size_t CharacterStart(std::string_view text, size_t at) {
  size_t start = at;
  while (start > 0 && at - start < 3 &&
         (static_cast<unsigned char>(text[start]) & 0xC0) == 0x80)
    --start;
  return Utf8SequenceLength(text.substr(start)) > at - start ? start : at;
}

}  // namespace

size_t Utf8SequenceLength(std::string_view text) {
  if (text.empty()) return 0;
  const auto b0 = static_cast<unsigned char>(text[0]);
  if (b0 < 0x80) return 1;
  size_t length = 0;
  uint32_t code = 0;
  if ((b0 & 0xE0) == 0xC0) {
    length = 2;
    code = b0 & 0x1F;
  } else if ((b0 & 0xF0) == 0xE0) {
    length = 3;
    code = b0 & 0x0F;
  } else if ((b0 & 0xF8) == 0xF0) {
    length = 4;
    code = b0 & 0x07;
  } else {
    return 0;
  }
  if (text.size() < length) return 0;
  for (size_t i = 1; i < length; ++i) {
    const auto b = static_cast<unsigned char>(text[i]);
    if ((b & 0xC0) != 0x80) return 0;
    code = (code << 6) | (b & 0x3F);
  }
  static const uint32_t kSmallest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < kSmallest[length] || code > 0x10FFFF ||
      (code >= 0xD800 && code <= 0xDFFF))
    return 0;
  return length;
}

std::string PrintableMessage(std::string_view text, size_t max_word_bytes) {
  std::string out;
  out.reserve(text.size() < 4096 ? text.size() : 4096);
  size_t i = 0;
  while (i < text.size()) {
    if (text[i] == ' ') {
      out += ' ';
      ++i;
      continue;
    }
    size_t end = text.find(' ', i);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view word = text.substr(i, end - i);
    if (max_word_bytes > 0 && word.size() > max_word_bytes) {
      const size_t head = CharacterStart(word, max_word_bytes / 2);
      const size_t tail =
          CharacterStart(word, word.size() - max_word_bytes / 2);
      AppendEscaped(word.substr(0, head), out);
      out += "...(" + std::to_string(tail - head) + " bytes)...";
      AppendEscaped(word.substr(tail), out);
    } else {
      AppendEscaped(word, out);
    }
    i = end;
  }
  return out;
}

}  // namespace objrec
