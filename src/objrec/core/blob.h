#pragma once

#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <string>
#include <type_traits>
#include <vector>

namespace objrec {

// Little binary serializer for trained models (recognizers, fusion). Values are
// stored with their in-memory bytes (objrec targets little-endian 64-bit
// machines), so a round trip is bit-exact.
class BlobWriter {
 public:
  // Starts the blob with the model's `kind` (recognizer name) and version.
  BlobWriter(const std::string& kind, uint32_t version);

  template <typename T>
  void Write(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(bytes_.data() + at, &value, sizeof(T));
  }
  void WriteString(const std::string& text);
  template <typename T>
  void WriteVector(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    Write<uint64_t>(values.size());
    const auto* p = reinterpret_cast<const uint8_t*>(values.data());
    bytes_.insert(bytes_.end(), p, p + values.size() * sizeof(T));
  }
  void WriteStrings(const std::vector<std::string>& values);
  // Any continuous or non-continuous cv::Mat; stored continuous.
  void WriteMat(const cv::Mat& mat);

  std::vector<uint8_t> Finish() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
};

// Reads what BlobWriter wrote. Every read checks the remaining size and
// throws objrec::Error ("<kind> model: truncated") instead of reading past
// the end.
class BlobReader {
 public:
  // Throws objrec::Error when the blob is of another kind or version.
  BlobReader(const std::vector<uint8_t>& bytes, const std::string& kind,
             uint32_t version);
  // Accepts the versions oldest..newest (a reader of a format that only
  // grew); version() tells which one the blob has. Throws objrec::Error
  // for another kind or a version outside the range.
  BlobReader(const std::vector<uint8_t>& bytes, const std::string& kind,
             uint32_t oldest, uint32_t newest);

  uint32_t version() const { return version_; }

  template <typename T>
  T Read() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, Take(sizeof(T)), sizeof(T));
    return value;
  }
  std::string ReadString();
  template <typename T>
  std::vector<T> ReadVector() {
    const uint64_t n = Read<uint64_t>();
    if (n > (bytes_.size() - offset_) / sizeof(T)) Truncated();
    std::vector<T> values(n);
    if (n) std::memcpy(values.data(), Take(n * sizeof(T)), n * sizeof(T));
    return values;
  }
  std::vector<std::string> ReadStrings();
  cv::Mat ReadMat();
  // Throws objrec::Error when bytes are left over.
  void Finish() const;

 private:
  const uint8_t* Take(size_t n);
  [[noreturn]] void Truncated() const;
  const std::vector<uint8_t>& bytes_;
  std::string kind_;
  size_t offset_ = 0;
  uint32_t version_ = 0;
};

}  // namespace objrec
