// mav-catalog DIR list|near|covers|verify: the image catalog from the command
// line (firmware/tools/catalog_cli.hpp).
#include <cstdio>

#include "firmware/tools/catalog_cli.hpp"
#include "hal/kit/command_line.hpp"

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("mav-catalog", [&] { return firmware::tools::run_catalog_cli(argc, argv, stdout, stderr); });
}
