#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace objrec {

// `text` made safe to print as one line of a terminal or a log: valid UTF-8
// is kept; every other byte is escaped as \xNN; line breaks, tabs, NUL and
// the other ASCII control characters become \n, \r, \t, \0 or \xNN. Runs of
// non-space characters longer than `max_word_bytes` (a 10 MB path) keep
// their first and last max_word_bytes / 2 bytes around "...(N bytes)...",
// cut on character boundaries. Never throws except std::bad_alloc.
std::string PrintableMessage(std::string_view text,
                             size_t max_word_bytes = 240);

// The length of the valid UTF-8 sequence at the start of `text` (1 to 4
// bytes), or 0 when it does not start with one (a stray continuation byte,
// an overlong form, a surrogate, a code point above U+10FFFF, a cut-off
// sequence or an empty text).
size_t Utf8SequenceLength(std::string_view text);

}  // namespace objrec
