#pragma once
// mav-catalog: lists and queries an image catalog (payload/catalog) from the
// command line, read-only (a running writer is not disturbed):
//   mav-catalog DIR list [MISSION]     every image, or a mission's, by id
//   mav-catalog DIR near X Y Z R       images taken within R m of (X, Y, Z), nearest first
//   mav-catalog DIR covers X Y         images whose floor footprint holds (X, Y, 0)
//   mav-catalog DIR covers SURFACE A B images that hold a point of the hold's floor, a wall
//                                      (south, north: A B = y z; east, west: x z) or its ceiling
//                                      (payload/catalog/hold_footprint.hpp), the hold --hold's box
//   mav-catalog DIR verify             re-reads every image: size and CRC-32 against its row
// --vehicle FILE: the vehicle description whose downward camera the
// footprint uses (default: the built-in firmware/vehicles/pelican.yaml).
// Exit status: 0, 1 the catalog cannot be read (or verify found a bad
// image), 2 bad arguments.
#include <cstdio>

namespace firmware::tools {

int run_catalog_cli(int argc, const char* const* argv, std::FILE* out, std::FILE* err);

}  // namespace firmware::tools
