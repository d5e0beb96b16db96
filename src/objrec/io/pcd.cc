#include "objrec/io/pcd.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <string_view>

#include "objrec/core/error.h"
#include "objrec/io/file_internal.h"
#include "objrec/io/limits.h"
#include "objrec/io/output.h"

namespace objrec {
namespace {

// One FIELDS entry of a PCD header.
struct PcdField {
  std::string name;
  int size = 0;       // Bytes per element.
  char type = 0;      // 'F', 'U' or 'I'.
  int count = 1;      // Elements per point.
  size_t offset = 0;  // Byte offset of the field within one point.
  size_t Bytes() const { return static_cast<size_t>(size) * count; }
};

enum class PcdData { kAscii, kBinary, kBinaryCompressed };

struct PcdHeader {
  std::vector<PcdField> fields;
  int64_t width = -1;
  int64_t height = -1;
  int64_t points = -1;
  PcdData data = PcdData::kAscii;
  size_t data_offset = 0;  // First byte after the DATA line.
  size_t point_bytes = 0;  // Sum of the fields' sizes.
};

std::vector<std::string> SplitWords(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream stream(line);
  std::string word;
  while (stream >> word) words.push_back(word);
  return words;
}

bool ParseInt(const std::string& text, int64_t& value) {
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

PcdHeader ParseHeader(const std::vector<uint8_t>& bytes,
                      const std::string& path) {
  const auto fail = [&path](const std::string& problem) {
    throw Error(path + ": corrupt PCD header: " + problem);
  };
  PcdHeader header;
  size_t pos = 0;
  bool have_data = false;
  std::vector<std::string> names;
  std::vector<int64_t> sizes, counts;
  std::vector<std::string> types;
  while (!have_data) {
    if (pos >= bytes.size()) fail("no DATA line (is this a PCD file?)");
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    const std::string line(bytes.begin() + pos, bytes.begin() + end);
    pos = end < bytes.size() ? end + 1 : end;
    const std::vector<std::string> words = SplitWords(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string& key = words[0];
    const std::vector<std::string> values(words.begin() + 1, words.end());
    const auto integers = [&](const std::string& what) {
      std::vector<int64_t> numbers;
      for (const std::string& value : values) {
        int64_t number = 0;
        if (!ParseInt(value, number) || number < 0)
          fail(what + " value '" + value + "' is not a non-negative integer");
        numbers.push_back(number);
      }
      return numbers;
    };
    const auto single = [&](const std::string& what) {
      if (values.size() != 1) fail(what + " needs exactly one value");
      return integers(what)[0];
    };
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = values;
    } else if (key == "SIZE") {
      sizes = integers("SIZE");
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      counts = integers("COUNT");
    } else if (key == "WIDTH") {
      header.width = single("WIDTH");
    } else if (key == "HEIGHT") {
      header.height = single("HEIGHT");
    } else if (key == "POINTS") {
      header.points = single("POINTS");
    } else if (key == "VIEWPOINT") {
      if (values.size() != 7) fail("VIEWPOINT needs 7 numbers");
    } else if (key == "DATA") {
      if (values.size() != 1) fail("DATA needs one value");
      if (values[0] == "ascii") {
        header.data = PcdData::kAscii;
      } else if (values[0] == "binary") {
        header.data = PcdData::kBinary;
      } else if (values[0] == "binary_compressed") {
        header.data = PcdData::kBinaryCompressed;
      } else {
        fail("unknown DATA '" + values[0] +
             "' (expected ascii, binary or binary_compressed)");
      }
      have_data = true;
    } else {
      fail("unknown line '" + line.substr(0, 40) + "'");
    }
  }
  header.data_offset = pos;

  if (names.empty()) fail("no FIELDS line");
  if (sizes.size() != names.size())
    fail("SIZE has " + std::to_string(sizes.size()) + " values for " +
         std::to_string(names.size()) + " FIELDS");
  if (types.size() != names.size())
    fail("TYPE has " + std::to_string(types.size()) + " values for " +
         std::to_string(names.size()) + " FIELDS");
  if (counts.empty()) counts.assign(names.size(), 1);
  if (counts.size() != names.size())
    fail("COUNT has " + std::to_string(counts.size()) + " values for " +
         std::to_string(names.size()) + " FIELDS");
  for (size_t i = 0; i < names.size(); ++i) {
    PcdField field;
    field.name = names[i];
    if (types[i].size() != 1 ||
        std::string("FUI").find(types[i][0]) == std::string::npos)
      fail("TYPE '" + types[i] + "' of field " + names[i] +
           " is not F, U or I");
    field.type = types[i][0];
    field.size = static_cast<int>(sizes[i]);
    const bool size_ok = field.type == 'F'
                             ? (field.size == 4 || field.size == 8)
                             : (field.size == 1 || field.size == 2 ||
                                field.size == 4 || field.size == 8);
    if (!size_ok)
      fail("field " + names[i] + " has unsupported SIZE " +
           std::to_string(sizes[i]) + " for TYPE " + types[i]);
    if (counts[i] < 1 || counts[i] > 100000)
      fail("field " + names[i] + " has invalid COUNT " +
           std::to_string(counts[i]));
    field.count = static_cast<int>(counts[i]);
    field.offset = header.point_bytes;
    // Each field is at most 8 x 100000 bytes, so the sum cannot overflow
    // before it passes the limit.
    header.point_bytes += field.Bytes();
    if (header.point_bytes > static_cast<size_t>(limits::kMaxPcdPointBytes))
      fail("the FIELDS take more than " +
           std::to_string(limits::kMaxPcdPointBytes) +
           " bytes per point (the limit, docs/limits.md)");
    header.fields.push_back(field);
  }
  if (header.width < 0) fail("no WIDTH line");
  if (header.height < 0) header.height = 1;
  if (header.height == 0 && header.width > 0) fail("HEIGHT is 0");
  // Both are below 2^63 (ParseInt), so compare before multiplying.
  if (header.width > limits::kMaxPcdPoints ||
      header.height > limits::kMaxPcdPoints ||
      header.width * header.height > limits::kMaxPcdPoints)
    fail("WIDTH x HEIGHT = " + std::to_string(header.width) + " x " +
         std::to_string(header.height) + " is more than the limit of " +
         std::to_string(limits::kMaxPcdPoints) + " points (docs/limits.md)");
  if (header.points < 0) header.points = header.width * header.height;
  if (header.points != header.width * header.height)
    fail("POINTS " + std::to_string(header.points) +
         " is not WIDTH x HEIGHT = " + std::to_string(header.width) + " x " +
         std::to_string(header.height));
  // At most 2^26 points of 2^16 bytes: the product fits in 64 bits.
  const uint64_t data_bytes =
      static_cast<uint64_t>(header.points) * header.point_bytes;
  if (data_bytes > static_cast<uint64_t>(limits::kMaxPcdDataBytes))
    fail(std::to_string(header.points) + " points of " +
         std::to_string(header.point_bytes) + " bytes are more than the " +
         std::to_string(limits::kMaxPcdDataBytes) +
         "-byte limit of a cloud's data (docs/limits.md)");
  return header;
}

// Decompresses LZF data (the format of liblzf, which PCD's binary_compressed
// uses) into exactly `out_size` bytes. A control byte below 32 starts a run of
// (control + 1) literal bytes; otherwise its top 3 bits give the length of a
// back reference (7 = read one more length byte) and its low 5 bits plus the
// next byte the distance back, both offset by small constants. Returns false
// when the stream is corrupt or does not produce exactly `out_size` bytes.
bool DecompressLzf(const uint8_t* in, size_t in_size, uint8_t* out,
                   size_t out_size) {
  size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned control = in[ip++];
    if (control < 32) {
      const size_t run = control + 1;
      if (ip + run > in_size || op + run > out_size) return false;
      std::memcpy(out + op, in + ip, run);
      ip += run;
      op += run;
      continue;
    }
    size_t length = control >> 5;
    if (length == 7) {
      if (ip >= in_size) return false;
      length += in[ip++];
    }
    length += 2;
    if (ip >= in_size) return false;
    const size_t distance = ((control & 0x1f) << 8) + in[ip++] + 1;
    if (distance > op || op + length > out_size) return false;
    // The source may overlap the destination (repeating patterns), so copy
    // byte by byte.
    for (size_t i = 0; i < length; ++i, ++op) out[op] = out[op - distance];
  }
  return op == out_size;
}

// The most bytes LZF can unpack from one input byte: a back reference of 3
// bytes (control, extra length 255, distance) yields 7 + 255 + 2 = 264.
constexpr uint64_t kMaxLzfExpansion = 88;

double ReadFloatValue(const uint8_t* p, int size) {
  if (size == 4) {
    float value;
    std::memcpy(&value, p, 4);
    return value;
  }
  double value;
  std::memcpy(&value, p, 8);
  return value;
}

// Reads a U or I value of 1, 2, 4 or 8 bytes; sets `overflow` when an
// unsigned 64-bit value does not fit in int64.
int64_t ReadIntegerValue(const uint8_t* p, const PcdField& field,
                         bool& overflow) {
  const bool is_signed = field.type == 'I';
  switch (field.size) {
    case 1:
      return is_signed ? int64_t{static_cast<int8_t>(*p)} : int64_t{*p};
    case 2: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return is_signed ? int64_t{static_cast<int16_t>(v)} : int64_t{v};
    }
    case 4: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return is_signed ? int64_t{static_cast<int32_t>(v)} : int64_t{v};
    }
    default: {
      uint64_t v;
      std::memcpy(&v, p, 8);
      if (!is_signed && v > uint64_t{std::numeric_limits<int64_t>::max()})
        overflow = true;
      return static_cast<int64_t>(v);
    }
  }
}

// Parses one ascii value of an integer field (or of a packed rgb float
// printed as the integer of its bits) into the field's `size` bytes, little
// endian. Returns "" or what is wrong with the text.
std::string ParseAsciiInteger(std::string_view text, const PcdField& field,
                              uint8_t* out) {
  bool negative = false;
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) {
    negative = text[0] == '-';
    text.remove_prefix(1);
  }
  if (text.empty() ||
      text.find_first_not_of("0123456789") != std::string_view::npos)
    return "is not an integer";
  uint64_t magnitude = 0;
  const auto [ptr, ec] =
      std::from_chars(text.data(), text.data() + text.size(), magnitude);
  if (ec != std::errc() || ptr != text.data() + text.size())
    return "is out of range of a 64-bit integer";
  const int bits = 8 * field.size;
  // A packed rgb float may be printed signed or unsigned.
  const bool is_signed = field.type == 'I' || field.type == 'F';
  const uint64_t max_positive =
      field.type == 'I'
          ? (uint64_t{1} << (bits - 1)) - 1
          : (bits == 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1);
  const uint64_t max_negative = is_signed ? uint64_t{1} << (bits - 1) : 0;
  if (negative ? magnitude > max_negative : magnitude > max_positive)
    return "does not fit in the field's " + std::to_string(field.size) +
           "-byte " + (field.type == 'U' ? "unsigned" : "signed") + " type";
  const uint64_t value = negative ? ~magnitude + 1 : magnitude;
  std::memcpy(out, &value, field.size);  // Little-endian truncation.
  return "";
}

// Parses one ascii value of a floating-point field ("nan" and "inf" are
// valid: PCL writes them for invalid points). Returns "" or the problem.
std::string ParseAsciiFloat(std::string_view text, const PcdField& field,
                            uint8_t* out) {
  // from_chars takes no '+'; PCD writers may print one.
  if (text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+')
    text.remove_prefix(1);
  double value = 0;
  const auto [ptr, ec] =
      std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range)
    return "is out of range of an 8-byte float";
  if (ec != std::errc() || ptr != text.data() + text.size())
    return "is not a number";
  if (field.size == 4) {
    if (std::isfinite(value) &&
        std::abs(value) > std::numeric_limits<float>::max())
      return "is out of range of a 4-byte float";
    const float f = static_cast<float>(value);
    std::memcpy(out, &f, 4);
  } else {
    std::memcpy(out, &value, 8);
  }
  return "";
}

// Converts the ascii data into the binary point-major layout.
std::vector<uint8_t> AsciiToBinary(const std::vector<uint8_t>& bytes,
                                   const PcdHeader& header,
                                   const std::string& path) {
  const size_t num_points = static_cast<size_t>(header.points);
  size_t values_per_point = 0;
  for (const PcdField& field : header.fields) values_per_point += field.count;
  // Every value takes at least one character: reject truncated files before
  // allocating for a header that promises more points than the file holds.
  // Both factors are bounded by the header's limits.
  if (bytes.size() - header.data_offset < num_points * values_per_point)
    throw Error(path + ": truncated ascii PCD data (too short for " +
                std::to_string(num_points) + " points)");
  std::vector<uint8_t> data(num_points * header.point_bytes);
  const char* p =
      reinterpret_cast<const char*>(bytes.data()) + header.data_offset;
  const char* end = reinterpret_cast<const char*>(bytes.data()) + bytes.size();
  std::string_view token;
  const auto next_token = [&]() -> bool {
    while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p == end) return false;
    const char* start = p;
    while (p < end && !std::isspace(static_cast<unsigned char>(*p))) ++p;
    token = std::string_view(start, p - start);
    return true;
  };
  for (size_t i = 0; i < num_points; ++i) {
    for (const PcdField& field : header.fields) {
      for (int e = 0; e < field.count; ++e) {
        if (!next_token())
          throw Error(path + ": truncated ascii PCD data (ends at point " +
                      std::to_string(i) + " of " + std::to_string(num_points) +
                      ")");
        uint8_t* out = data.data() + i * header.point_bytes + field.offset +
                       static_cast<size_t>(e) * field.size;
        // Some writers print a packed rgb float as the integer of its bits.
        const bool integer_rgb =
            field.type == 'F' && field.name == "rgb" && field.size == 4 &&
            token.find_first_not_of("+-0123456789") == std::string_view::npos;
        const std::string problem = field.type == 'F' && !integer_rgb
                                        ? ParseAsciiFloat(token, field, out)
                                        : ParseAsciiInteger(token, field, out);
        if (!problem.empty())
          throw Error(
              path + ": bad ascii value '" + std::string(token.substr(0, 40)) +
              (token.size() > 40 ? "..." : "") + "' for field " + field.name +
              " (TYPE " + field.type + ", SIZE " + std::to_string(field.size) +
              ") at point " + std::to_string(i) + ": " + problem);
      }
    }
  }
  return data;
}

}  // namespace

PointCloudData ReadPcd(const std::string& path) {
  return DecodePcd(io_internal::ReadFileBytes(path, limits::kMaxPcdFileBytes),
                   path);
}

PointCloudData DecodePcd(const std::vector<uint8_t>& bytes,
                         const std::string& path) {
  const PcdHeader header = ParseHeader(bytes, path);
  const size_t num_points = static_cast<size_t>(header.points);
  const size_t data_bytes = num_points * header.point_bytes;

  // Locate each field's values: `base[f]` is the first value of field f and
  // `stride[f]` the distance between consecutive points.
  std::vector<uint8_t> owned;
  const uint8_t* data = nullptr;
  bool field_major = false;
  switch (header.data) {
    case PcdData::kAscii:
      owned = AsciiToBinary(bytes, header, path);
      data = owned.data();
      break;
    case PcdData::kBinary:
      if (bytes.size() - header.data_offset < data_bytes)
        throw Error(path + ": truncated binary PCD data (" +
                    std::to_string(bytes.size() - header.data_offset) +
                    " bytes, header needs " + std::to_string(data_bytes) + ")");
      data = bytes.data() + header.data_offset;
      break;
    case PcdData::kBinaryCompressed: {
      if (bytes.size() - header.data_offset < 8)
        throw Error(path + ": truncated compressed PCD data (no size words)");
      uint32_t compressed_size, uncompressed_size;
      std::memcpy(&compressed_size, bytes.data() + header.data_offset, 4);
      std::memcpy(&uncompressed_size, bytes.data() + header.data_offset + 4, 4);
      if (uncompressed_size != data_bytes)
        throw Error(path + ": compressed PCD data unpacks to " +
                    std::to_string(uncompressed_size) + " bytes but " +
                    std::to_string(num_points) + " points of " +
                    std::to_string(header.point_bytes) + " bytes need " +
                    std::to_string(data_bytes));
      if (bytes.size() - header.data_offset - 8 < compressed_size)
        throw Error(path + ": truncated compressed PCD data (" +
                    std::to_string(bytes.size() - header.data_offset - 8) +
                    " of " + std::to_string(compressed_size) + " bytes)");
      // Refuse a size the stream cannot unpack to before allocating for it.
      if (uncompressed_size > kMaxLzfExpansion * compressed_size)
        throw Error(path + ": corrupt compressed PCD data (" +
                    std::to_string(compressed_size) +
                    " compressed bytes cannot unpack to " +
                    std::to_string(uncompressed_size) + ")");
      owned.resize(data_bytes);
      if (data_bytes > 0 &&
          !DecompressLzf(bytes.data() + header.data_offset + 8, compressed_size,
                         owned.data(), data_bytes))
        throw Error(path + ": corrupt LZF-compressed PCD data");
      data = owned.data();
      field_major = true;
      break;
    }
  }
  const auto base = [&](const PcdField& field) {
    // An empty cloud has no data to point into.
    if (num_points == 0) return data;
    return data + (field_major ? num_points * field.offset : field.offset);
  };
  const auto stride = [&](const PcdField& field) {
    return field_major ? field.Bytes() : header.point_bytes;
  };
  const auto find = [&](const std::string& name) -> const PcdField* {
    for (const PcdField& field : header.fields)
      if (field.name == name) return &field;
    return nullptr;
  };

  PointCloudData cloud;
  cloud.width = static_cast<int>(header.width);
  cloud.height = static_cast<int>(header.height);
  cloud.organized = header.height > 1;

  const char* const kAxes[] = {"x", "y", "z"};
  std::vector<float>* const outputs[] = {&cloud.x, &cloud.y, &cloud.z};
  for (int a = 0; a < 3; ++a) {
    const PcdField* field = find(kAxes[a]);
    if (field == nullptr)
      throw Error(path + ": PCD has no '" + kAxes[a] +
                  "' field (x y z needed)");
    if (field->type != 'F')
      throw Error(path + ": PCD field '" + kAxes[a] + "' must have TYPE F");
    std::vector<float>& out = *outputs[a];
    out.resize(num_points);
    const uint8_t* p = base(*field);
    const size_t step = stride(*field);
    for (size_t i = 0; i < num_points; ++i, p += step)
      out[i] = static_cast<float>(ReadFloatValue(p, field->size));
  }

  const PcdField* color = find("rgba");
  if (color == nullptr) color = find("rgb");
  if (color != nullptr) {
    if (color->size != 4)
      throw Error(path + ": PCD colour field '" + color->name +
                  "' must have SIZE 4 (packed 0xAARRGGBB)");
    cloud.r.resize(num_points);
    cloud.g.resize(num_points);
    cloud.b.resize(num_points);
    const uint8_t* p = base(*color);
    const size_t step = stride(*color);
    for (size_t i = 0; i < num_points; ++i, p += step) {
      uint32_t packed;
      std::memcpy(&packed, p, 4);
      cloud.r[i] = static_cast<uint8_t>((packed >> 16) & 0xff);
      cloud.g[i] = static_cast<uint8_t>((packed >> 8) & 0xff);
      cloud.b[i] = static_cast<uint8_t>(packed & 0xff);
    }
  }

  if (const PcdField* label = find("label")) {
    if (label->type == 'F')
      throw Error(path +
                  ": PCD field 'label' must be an integer (TYPE U or I)");
    cloud.label.resize(num_points);
    const uint8_t* p = base(*label);
    const size_t step = stride(*label);
    for (size_t i = 0; i < num_points; ++i, p += step) {
      bool overflow = false;
      const int64_t value = ReadIntegerValue(p, *label, overflow);
      if (overflow || value > std::numeric_limits<int32_t>::max() ||
          value < std::numeric_limits<int32_t>::min())
        throw Error(path + ": label " + std::to_string(value) + " of point " +
                    std::to_string(i) + " does not fit in 32 bits");
      cloud.label[i] = static_cast<int32_t>(value);
    }
  }
  return cloud;
}

void WritePcd(const PointCloudData& cloud, const std::string& path) {
  const size_t n = static_cast<size_t>(cloud.width) * cloud.height;
  if (cloud.width < 0 || cloud.height < 0 || cloud.x.size() != n ||
      cloud.y.size() != n || cloud.z.size() != n)
    throw Error(path + ": cannot write PCD: x/y/z must have width x height = " +
                std::to_string(n) + " values");
  const bool has_color = cloud.HasColor();
  if (has_color &&
      (cloud.r.size() != n || cloud.g.size() != n || cloud.b.size() != n))
    throw Error(path + ": cannot write PCD: r/g/b must have " +
                std::to_string(n) + " values or be empty");
  const bool has_label = cloud.HasLabels();
  if (has_label && cloud.label.size() != n)
    throw Error(path + ": cannot write PCD: label must have " +
                std::to_string(n) + " values or be empty");

  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format\n"
         << "VERSION 0.7\n"
         << "FIELDS x y z" << (has_color ? " rgba" : "")
         << (has_label ? " label" : "") << "\n"
         << "SIZE 4 4 4" << (has_color ? " 4" : "") << (has_label ? " 4" : "")
         << "\n"
         << "TYPE F F F" << (has_color ? " U" : "") << (has_label ? " I" : "")
         << "\n"
         << "COUNT 1 1 1" << (has_color ? " 1" : "") << (has_label ? " 1" : "")
         << "\n"
         << "WIDTH " << cloud.width << "\n"
         << "HEIGHT " << cloud.height << "\n"
         << "VIEWPOINT 0 0 0 1 0 0 0\n"
         << "POINTS " << n << "\n"
         << "DATA binary\n";
  const size_t point_bytes = 12 + (has_color ? 4 : 0) + (has_label ? 4 : 0);
  std::string data(n * point_bytes, '\0');
  char* out = data.data();
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(out, &cloud.x[i], 4);
    std::memcpy(out + 4, &cloud.y[i], 4);
    std::memcpy(out + 8, &cloud.z[i], 4);
    out += 12;
    if (has_color) {
      const uint32_t packed = (uint32_t{0xff} << 24) |
                              (uint32_t{cloud.r[i]} << 16) |
                              (uint32_t{cloud.g[i]} << 8) | cloud.b[i];
      std::memcpy(out, &packed, 4);
      out += 4;
    }
    if (has_label) {
      std::memcpy(out, &cloud.label[i], 4);
      out += 4;
    }
  }
  WriteOutputFile(path, header.str() + data);
}

}  // namespace objrec
