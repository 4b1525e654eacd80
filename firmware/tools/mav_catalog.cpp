// mav-catalog DIR list|near|covers|verify: the image catalog from the command
// line (firmware/tools/catalog_cli.hpp).
#include <cstdio>

#include "firmware/tools/catalog_cli.hpp"

int main(int argc, char** argv) { return firmware::tools::run_catalog_cli(argc, argv, stdout, stderr); }
