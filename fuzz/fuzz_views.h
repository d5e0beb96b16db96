#pragma once

// Small synthetic candidates for the model-blob harnesses and their seeds
// (not installed): a textured colour crop with a round mask, its depth and
// the 3-D points of a sphere or box, different for each object.

#include <Eigen/Core>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"

namespace objrec::fuzz {

inline Candidate MakeCandidate(int object, int view) {
  cv::RNG rng(1000 * object + view + 1);
  Candidate c;
  const int side = 64;
  c.bbox = cv::Rect(300, 200, side, side);
  c.crop = cv::Mat(side, side, CV_8UC3, cv::Scalar(40 * object, 90, 200));
  for (int i = 0; i < 12; ++i) {
    const cv::Point a(rng.uniform(0, side), rng.uniform(0, side));
    const cv::Point b(rng.uniform(0, side), rng.uniform(0, side));
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256),
                            (60 * object + 30 * i) % 256);
    if (i % 2 == 0) {
      cv::rectangle(c.crop, a, b, colour, cv::FILLED);
    } else {
      cv::circle(c.crop, a, rng.uniform(2, 12), colour, cv::FILLED);
    }
  }
  c.mask = cv::Mat::zeros(side, side, CV_8UC1);
  cv::circle(c.mask, {side / 2, side / 2}, side / 2 - 2, cv::Scalar(255),
             cv::FILLED);
  c.camera.width = 640;
  c.camera.height = 480;
  c.camera.fx = c.camera.fy = 525;
  c.camera.cx = 319.5;
  c.camera.cy = 239.5;
  c.crop_depth = cv::Mat(side, side, CV_32FC1, cv::Scalar(0.7f));
  const double radius = 0.03 + 0.01 * object;
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) {
      const double theta = M_PI * (i + 0.5) / 30, phi = 2 * M_PI * j / 30;
      Eigen::Vector3f p(std::sin(theta) * std::cos(phi),
                        std::sin(theta) * std::sin(phi), std::cos(theta));
      if (object % 2 == 1) p /= p.cwiseAbs().maxCoeff();  // A box.
      c.points.push_back(p * radius + Eigen::Vector3f(0, 0, 0.7f));
      c.point_colors.emplace_back(40 * object, 90, 200);
    }
  }
  ComputeCentroidAndExtent(c);
  return c;
}

// Two views of each of `objects` objects, labelled obj0, obj1, ...
inline std::vector<View> MakeViews(int objects) {
  std::vector<View> views;
  for (int object = 0; object < objects; ++object) {
    for (int view = 0; view < 2; ++view) {
      View v;
      v.candidate = MakeCandidate(object, view);
      v.label = "obj" + std::to_string(object);
      v.source = "fuzz";
      v.view_name = std::to_string(view);
      views.push_back(std::move(v));
    }
  }
  return views;
}

}  // namespace objrec::fuzz
