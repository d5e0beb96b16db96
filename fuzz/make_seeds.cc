// make_seeds OUT: writes the seed corpus of every harness into OUT/<harness>/
// with objrec's own writers (WritePcd, WriteCameraJson, cv::imencode, the
// recognizers' Save()), so that no binary corpus is kept in the repository.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "fuzz/fuzz_views.h"
#include "objrec/core/frame.h"
#include "objrec/fusion/fusion_model.h"
#include "objrec/io/camera_json.h"
#include "objrec/io/pcd.h"
#include "objrec/recognizers/registry.h"

namespace fs = std::filesystem;

namespace objrec::fuzz {
namespace {

std::string ReadAll(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(stream),
          std::istreambuf_iterator<char>()};
}

class Corpus {
 public:
  // `tag` keeps the seeds of several Corpus objects of one harness apart.
  Corpus(const fs::path& root, const std::string& harness,
         const std::string& tag = "seed")
      : dir_(root / harness), tag_(tag) {
    fs::create_directories(dir_);
  }
  void Add(std::string_view bytes) {
    WriteFile(dir_ / (tag_ + "_" + std::to_string(count_++)), bytes);
  }

 private:
  fs::path dir_;
  std::string tag_;
  int count_ = 0;
};

std::string Join(const std::vector<std::string>& parts) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += kPartSeparator;
    out += parts[i];
  }
  return out;
}

std::string Encode(const std::string& ext, const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  if (!cv::imencode(ext, image, bytes)) std::abort();
  return std::string(bytes.begin(), bytes.end());
}

cv::Mat ColourImage(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  cv::randu(image, 0, 255);
  return image;
}

// An organized w x h cloud that is a pinhole projection (fx = fy = 20).
PointCloudData PinholeCloud(int w, int h, bool colour, bool labels) {
  PointCloudData cloud;
  cloud.width = w;
  cloud.height = h;
  cloud.organized = h > 1;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = 0.8f + 0.01f * ((u + v) % 3);
      const bool hole = (u + 2 * v) % 7 == 0;
      const float nan = std::numeric_limits<float>::quiet_NaN();
      cloud.x.push_back(hole ? nan : (u - (w - 1) / 2.f) * z / 20.f);
      cloud.y.push_back(hole ? nan : (v - (h - 1) / 2.f) * z / 20.f);
      cloud.z.push_back(hole ? nan : z);
      if (colour) {
        cloud.r.push_back(u * 30);
        cloud.g.push_back(v * 40);
        cloud.b.push_back(200);
      }
      if (labels) cloud.label.push_back(u / 3);
    }
  }
  return cloud;
}

// LZF data of only literal runs, which any LZF decoder accepts.
std::string LiteralLzf(const std::string& data) {
  std::string out;
  for (size_t i = 0; i < data.size(); i += 32) {
    const size_t run = std::min<size_t>(32, data.size() - i);
    out += static_cast<char>(run - 1);
    out += data.substr(i, run);
  }
  return out;
}

void PcdSeeds(const fs::path& root, const fs::path& tmp) {
  Corpus corpus(root, "pcd");
  const fs::path file = tmp / "seed.pcd";
  for (const PointCloudData& cloud :
       {PinholeCloud(8, 6, true, true), PinholeCloud(5, 4, false, false)}) {
    WritePcd(cloud, file.string());
    corpus.Add(ReadAll(file));
  }
  // An unorganized cloud on the pixels of the 640x480 Kinect camera.
  PointCloudData flat;
  flat.width = 6;
  flat.height = 1;
  for (int i = 0; i < 6; ++i) {
    const float z = 1.0f;
    flat.x.push_back((100 + 10 * i - 319.5f) * z / 525.f);
    flat.y.push_back((50 + 7 * i - 239.5f) * z / 525.f);
    flat.z.push_back(z);
  }
  WritePcd(flat, file.string());
  corpus.Add(ReadAll(file));
  const std::string header =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb label\nSIZE 4 4 4 4 2\n"
      "TYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 2\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\n";
  corpus.Add(header +
             "DATA ascii\n-0.04 -0.02 0.8 4.2108e+06 1\n0 -0.02 0.8 255 2\n"
             "0.04 -0.02 0.8 16711680 3\nnan nan nan 0 0\n0 0.02 0.8 -1 5\n"
             "0.04 0.02 0.8 +65280 65535\n");
  // binary_compressed: the fields one after the other.
  const int n = 6;
  std::string planar;
  const float xs[] = {-0.04f, 0, 0.04f, -0.04f, 0, 0.04f};
  const float ys[] = {-0.02f, -0.02f, -0.02f, 0.02f, 0.02f, 0.02f};
  for (int field = 0; field < 5; ++field) {
    for (int i = 0; i < n; ++i) {
      if (field == 4) {
        const uint16_t label = i;
        planar.append(reinterpret_cast<const char*>(&label), 2);
        continue;
      }
      const float value = field == 0   ? xs[i]
                          : field == 1 ? ys[i]
                          : field == 2 ? 0.8f
                                       : 0.0f;
      planar.append(reinterpret_cast<const char*>(&value), 4);
    }
  }
  const std::string packed = LiteralLzf(planar);
  const uint32_t sizes[] = {static_cast<uint32_t>(packed.size()),
                            static_cast<uint32_t>(planar.size())};
  corpus.Add(header + "DATA binary_compressed\n" +
             std::string(reinterpret_cast<const char*>(sizes), 8) + packed);
}

Frame SmallFrame(bool separate_depth) {
  Frame frame;
  frame.color_camera.width = 16;
  frame.color_camera.height = 12;
  frame.color_camera.fx = frame.color_camera.fy = 20;
  frame.color_camera.cx = 7.5;
  frame.color_camera.cy = 5.5;
  frame.depth_camera = frame.color_camera;
  if (separate_depth) {
    frame.depth_camera = frame.color_camera.Scaled(0.5);
    frame.depth_camera.distortion = {0.01, -0.002, 0, 0, 0};
    frame.color_from_depth.translation() = Eigen::Vector3d(0.025, 0, 0);
    frame.world_from_camera = Eigen::Isometry3d::Identity();
    frame.world_from_camera->translation() = Eigen::Vector3d(0.1, 0.2, 1.3);
  }
  frame.color =
      ColourImage(frame.color_camera.width, frame.color_camera.height);
  frame.depth = cv::Mat(frame.depth_camera.height, frame.depth_camera.width,
                        CV_16UC1, cv::Scalar(800));
  frame.depth(cv::Rect(0, 0, 3, 2)) = 0;
  frame.labels = cv::Mat(frame.depth.size(), CV_32SC1, cv::Scalar(0));
  frame.labels(cv::Rect(2, 2, 4, 4)) = 3;
  return frame;
}

void FrameSeeds(const fs::path& root, const fs::path& tmp) {
  Corpus json(root, "camera_json");
  Corpus folder(root, "frame_folder");
  const fs::path file = tmp / "camera.json";
  for (bool separate : {false, true}) {
    const Frame frame = SmallFrame(separate);
    WriteCameraJson(frame, file.string());
    const std::string camera = ReadAll(file);
    json.Add(camera);
    cv::Mat labels16;
    frame.labels.convertTo(labels16, CV_16UC1);
    const std::vector<std::string> parts = {camera, Encode(".png", frame.color),
                                            Encode(".png", frame.depth),
                                            Encode(".png", labels16)};
    folder.Add(std::string(1, '\0') + Join(parts));
    std::vector<std::string> jpeg = parts;
    jpeg[1] = Encode(".jpg", frame.color);
    folder.Add(std::string(1, '\x08') + Join(jpeg));
  }
  json.Add(R"({"color": {"width": 4, "height": 3, "fx": 1e6, "fy": 1,
    "cx": -1e6, "cy": 0, "distortion": [0, 0, 0, 0, 0, 0, 0, 0]},
    "depth_scale_m": 1, "version": 1})");
}

void ImageSeeds(const fs::path& root) {
  Corpus corpus(root, "image_crop");
  const cv::Mat image = ColourImage(12, 10);
  cv::Mat mask = cv::Mat::zeros(10, 12, CV_8UC1);
  mask(cv::Rect(3, 2, 5, 5)) = 255;
  const char* const kExtensions[] = {".png", ".jpg", ".bmp", ".tif"};
  for (int e = 0; e < 4; ++e) {
    corpus.Add(std::string(1, static_cast<char>(e | (5 << 3))) +
               Encode(kExtensions[e], image));
  }
  corpus.Add(std::string(1, '\x04') +
             Encode(".png", cv::Mat(image.size(), CV_16UC3, cv::Scalar(9))));
  corpus.Add(std::string(1, '\0') +
             Join({Encode(".png", image), Encode(".png", mask)}));
}

void TextSeeds(const fs::path& root) {
  Corpus dataset(root, "dataset");
  dataset.Add(std::string(1, '\0') +
              "path,label\na.png,obj1\nsub/c.png,obj2\n");
  dataset.Add(
      std::string(1, '\0') +
      "path,label,view\nf,obj3,0\nb.pcd, obj4 ,1\n\nsub/../a.png,x,2\n");
  dataset.Add(std::string(1, '\x01') + "path,label\n../x.png,o\n/etc/x,o\n");
  dataset.Add(std::string(1, '\0') + "path,label\nloop,o\ngone,p\n");
  dataset.Add(std::string(1, '\x02') +
              "obj1__0.png\nobj2__90.jpg\nx_mask.png\n");

  Corpus spec(root, "recognizer_spec");
  for (const char* text :
       {"hs_histogram:h_bins=30,s_bins=32,metric=bhattacharyya",
        "hs_histogram:v_bins=4", "correlogram:distances=2,size_px=64",
        "sift_match:ratio=0.8,min_inliers=8,ransac_threshold_px=4",
        "shape:descriptor=cvfh,normal_radius_m=0.01",
        "bow:descriptor=gray,orientation=radial,d_step=4,words=50",
        "bow:classifier=nbnn,nbnn_neighbors=5,root_sift=true",
        "bow_fused:orientation=local,soft_words=3,soft_sigma=0.5", "shape"})
    spec.Add(text);

  Corpus config(root, "config");
  config.Add(
      "threads = 2\nlog-level = \"debug\"\n[segment]\nmethod = "
      "\"paper\"\nvoxel_size_m = 0.01\n");
  config.Add(
      "# comment\nseed = 7\n[eval.views]\ntrain-views = [1, 2, 4]\n"
      "rotate = true\n");
  config.Add("[segment]\nplane_max_iterations = 200\nFRAME = [\"a\", \"b\"]\n");
}

void ModelSeeds(const fs::path& root) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  const std::vector<View> views = MakeViews(3);
  const std::pair<const char*, const char*> kModels[] = {
      {"hs_histogram", "hs_histogram"},
      {"hs_histogram", "hs_histogram:h_bins=8,s_bins=4,v_bins=4"},
      {"hs_histogram", "hs_histogram:h_bins=1,s_bins=1,v_bins=16,bands=3"},
      {"sift_match", "sift_match"},
      {"shape", "shape"},
      {"silhouette", "silhouette"},
      {"correlogram", "correlogram:h_bins=4,s_bins=2,v_bins=2,distances=2"},
      {"correlogram", "correlogram:h_bins=1,s_bins=1,v_bins=16,bands=3"},
      {"bow", "bow:words=8,d_step=16"},
      {"bow", "bow:classifier=nbnn,nbnn_neighbors=2,d_step=4"},
      {"bow_fused", "bow_fused:words=8,d_step=16"}};
  int tag = 0;
  for (const auto& [name, spec] : kModels) {
    Corpus corpus(root, std::string("load_") + name,
                  "seed" + std::to_string(tag++));
    std::unique_ptr<Recognizer> recognizer = registry.Create(spec);
    try {
      recognizer->Train(views);
      const std::vector<uint8_t> blob = recognizer->Save();
      corpus.Add(std::string_view(reinterpret_cast<const char*>(blob.data()),
                                  blob.size()));
    } catch (const Error& e) {
      std::fprintf(stderr, "make_seeds: %s: %s\n", spec, e.what());
      std::exit(1);
    }
  }
}

// Fusion blobs of each classifier and feature kind, trained on scores of
// two recognizers over three objects (the first names them right).
void FusionSeeds(const fs::path& root) {
  FusionSamples samples;
  samples.labels = LabelSet({"a", "b", "c"});
  samples.recognizers = {"first", "second"};
  for (int t = 0; t < 3; ++t) {
    for (int k = 0; k < 8; ++k) {
      std::vector<Scores> scores;
      for (int r = 0; r < 2; ++r) {
        Scores s = Scores::Make(3, Polarity::kSimilarity);
        for (int j = 0; j < 3; ++j) s.values[j] = 0.1 * ((j * 7 + k + r) % 5);
        s.values[t] += r == 0 ? 1.0 : 0.3;
        scores.push_back(s);
      }
      samples.scores.push_back(scores);
      samples.truth.push_back(t);
    }
  }
  Corpus corpus(root, "load_fusion", "seed");
  for (const ClassifierType type :
       {ClassifierType::kSvm, ClassifierType::kTree, ClassifierType::kMlp}) {
    for (const FusionFeatures features :
         {FusionFeatures::kObject, FusionFeatures::kRank}) {
      FusionOptions options;
      options.classifier.type = type;
      options.features = features;
      FusionModel model(options);
      try {
        model.Train(samples, {nullptr, 1});
      } catch (const Error& e) {
        std::fprintf(stderr, "make_seeds: fusion: %s\n", e.what());
        std::exit(1);
      }
      const std::vector<uint8_t> blob = model.Save();
      corpus.Add(std::string_view(reinterpret_cast<const char*>(blob.data()),
                                  blob.size()));
    }
  }
}

}  // namespace
}  // namespace objrec::fuzz

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT\n");
    return 2;
  }
  const fs::path root = argv[1];
  const fs::path tmp = root / "tmp";
  fs::create_directories(tmp);
  objrec::fuzz::PcdSeeds(root, tmp);
  objrec::fuzz::FrameSeeds(root, tmp);
  objrec::fuzz::ImageSeeds(root);
  objrec::fuzz::TextSeeds(root);
  objrec::fuzz::ModelSeeds(root);
  objrec::fuzz::FusionSeeds(root);
  fs::remove_all(tmp);
  return 0;
}
