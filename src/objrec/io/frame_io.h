#pragma once

#include <string>

#include "objrec/core/frame.h"
#include "objrec/io/pcd.h"

namespace objrec {

// What a path given to objrec holds.
enum class InputKind {
  kFrameFolder,  // A folder with camera.json, color.png|jpg and depth.png.
  kPcd,          // A .pcd point cloud.
  kImage,        // A colour image (.png .jpg .jpeg .bmp .tif .tiff).
};

// Classifies `path` by what it is: a folder containing camera.json is a
// frame folder, a file ending in .pcd a PCD, a file with an image extension
// (any case) an image. Does not read the files. Throws objrec::Error naming
// the path and what was expected when it does not exist, is an empty folder,
// a folder without camera.json, or a file of another type.
InputKind DetectInputKind(const std::string& path);

// Reads an RGB-D frame from a frame folder or a .pcd file (see
// DetectInputKind) and sets frame.source = path.
//
// Frame folder: camera.json (see camera_json.h), color.png or color.jpg
// (CV_8UC3 BGR), depth.png (16-bit, units of depth_scale_m, in the depth
// camera's grid) and optionally labels.png (8/16-bit ground-truth labels in
// the depth grid, read into frame.labels as CV_32SC1). The depth stays
// CV_16UC1.
//
// PCD: ReadPcd then FrameFromPointCloud.
//
// Throws objrec::Error naming the file for an image path ("is an image, not
// an RGB-D frame"), missing or unreadable files, and images whose size does
// not match camera.json.
Frame ReadFrame(const std::string& path);

// The file stem a frame's outputs are named after: test0 for test0.pcd, the
// folder's name for a frame folder (a trailing '/' ignored), run_1000_000000000
// for frame run.bag@1000.000000000 of a bag (so that frames within one second
// stay apart). Looks at the file system only to tell a folder from a file;
// never throws.
std::string FrameStem(const std::string& path);

// Writes `frame` as a frame folder `dir` (created when missing): color.png,
// depth.png (16-bit), camera.json and, when frame.labels is set, labels.png
// (16-bit). CV_16UC1 depth is written unchanged with the frame's
// depth_scale_m. CV_32FC1 depth (value * depth_scale_m metres) is quantised
// to 0.0001 m per unit when its largest value is below 6.5 m, else to
// 0.001 m per unit, and that scale goes into camera.json; a valid depth never
// becomes 0. Throws objrec::Error when the frame fails Frame::Check, has no
// depth, has depth beyond 65.5 m, labels outside [0, 65535], or a file cannot
// be written.
void WriteFrameFolder(const Frame& frame, const std::string& dir);

// Turns a point cloud into a registered RGB-D frame; `source` (usually the
// file name) goes into frame.source and error messages.
//
// Organized cloud (height > 1): the pinhole camera is fitted to the points by
// least squares, u = fx * x / z + cx and v = fy * y / z + cy over the finite
// points, for an image of width x height pixels without distortion; the
// fit must explain every point to within 0.5 px. Unorganized cloud: the
// finite points must project, with a 640x480 camera with fx = fy = 525 and
// (cx, cy) = (319.5, 239.5) or (320, 240), to within 0.02 px of distinct
// integer pixels; they are re-organized onto that grid.
//
// The frame has colour = depth camera, identity color_from_depth, colour from
// the cloud's rgb (black without colour; black at pixels no point maps to),
// depth CV_32FC1 = z in metres with depth_scale_m = 1 (0 at non-finite
// points), and labels CV_32SC1 from the label field when present (0 at
// non-finite points). Throws objrec::Error naming `source` when the cloud has
// no finite points, the fit fails, or an unorganized cloud fits no known
// camera.
Frame FrameFromPointCloud(const PointCloudData& cloud,
                          const std::string& source);

}  // namespace objrec
