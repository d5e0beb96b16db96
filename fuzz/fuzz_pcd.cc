// PCD reader: the bytes of a PCD file, then the frame made of the cloud.

#include <cstdint>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/pcd.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  objrec::fuzz::ExpectCleanOutcome([&] {
    const objrec::PointCloudData cloud = objrec::DecodePcd(bytes, "fuzz.pcd");
    objrec::FrameFromPointCloud(cloud, "fuzz.pcd");
  });
  return 0;
}
