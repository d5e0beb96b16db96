#include "objrec/core/blob.h"

#include "objrec/core/error.h"

namespace objrec {
namespace {
constexpr uint32_t kMagic = 0x4d52424f;  // "OBRM"
}  // namespace

BlobWriter::BlobWriter(const std::string& kind, uint32_t version) {
  Write(kMagic);
  WriteString(kind);
  Write(version);
}

void BlobWriter::WriteString(const std::string& text) {
  Write<uint64_t>(text.size());
  bytes_.insert(bytes_.end(), text.begin(), text.end());
}

void BlobWriter::WriteStrings(const std::vector<std::string>& values) {
  Write<uint64_t>(values.size());
  for (const auto& v : values) WriteString(v);
}

void BlobWriter::WriteMat(const cv::Mat& mat) {
  Write<int32_t>(mat.rows);
  Write<int32_t>(mat.cols);
  Write<int32_t>(mat.type());
  const cv::Mat continuous = mat.isContinuous() ? mat : mat.clone();
  const size_t n = continuous.total() * continuous.elemSize();
  bytes_.insert(bytes_.end(), continuous.data, continuous.data + n);
}

BlobReader::BlobReader(const std::vector<uint8_t>& bytes,
                       const std::string& kind, uint32_t version)
    : BlobReader(bytes, kind, version, version) {}

BlobReader::BlobReader(const std::vector<uint8_t>& bytes,
                       const std::string& kind, uint32_t oldest,
                       uint32_t newest)
    : bytes_(bytes), kind_(kind) {
  if (bytes.size() < sizeof(kMagic) || Read<uint32_t>() != kMagic)
    throw Error(kind + " model: not an objrec model blob");
  const std::string stored = ReadString();
  if (stored != kind)
    throw Error(kind + " model: the blob holds a '" + stored + "' model");
  version_ = Read<uint32_t>();
  if (version_ < oldest || version_ > newest)
    throw Error(kind + " model: format version " + std::to_string(version_) +
                ", this objrec reads version " +
                (oldest == newest ? std::to_string(newest)
                                  : std::to_string(oldest) + " to " +
                                        std::to_string(newest)) +
                "; retrain it");
}

const uint8_t* BlobReader::Take(size_t n) {
  if (n > bytes_.size() - offset_) Truncated();
  const uint8_t* p = bytes_.data() + offset_;
  offset_ += n;
  return p;
}

void BlobReader::Truncated() const {
  throw Error(kind_ + " model: truncated blob");
}

std::string BlobReader::ReadString() {
  const uint64_t n = Read<uint64_t>();
  if (n > bytes_.size()) Truncated();
  const uint8_t* p = Take(n);
  return std::string(reinterpret_cast<const char*>(p), n);
}

std::vector<std::string> BlobReader::ReadStrings() {
  const uint64_t n = Read<uint64_t>();
  if (n > bytes_.size()) Truncated();
  std::vector<std::string> values;
  for (uint64_t i = 0; i < n; ++i) values.push_back(ReadString());
  return values;
}

cv::Mat BlobReader::ReadMat() {
  const int rows = Read<int32_t>(), cols = Read<int32_t>(),
            type = Read<int32_t>();
  if (rows < 0 || cols < 0 || (type & ~CV_MAT_TYPE_MASK) != 0 ||
      CV_MAT_DEPTH(type) > CV_16F)
    throw Error(kind_ + " model: corrupt matrix");
  // Check the size against the bytes left before allocating for it.
  const uint64_t element_bytes = CV_ELEM_SIZE(type);
  if (rows > 0 && cols > 0 &&
      uint64_t(rows) * uint64_t(cols) >
          (bytes_.size() - offset_) / element_bytes)
    Truncated();
  cv::Mat mat(rows, cols, type);
  const size_t n = mat.total() * mat.elemSize();
  if (n) std::memcpy(mat.data, Take(n), n);
  return mat;
}

void BlobReader::Finish() const {
  if (offset_ != bytes_.size())
    throw Error(kind_ + " model: unexpected bytes after the model");
}

}  // namespace objrec
