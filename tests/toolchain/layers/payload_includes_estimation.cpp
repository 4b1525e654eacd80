// A file of the payload layer that includes the fusion. It must not compile
// with a payload library's include path: the catalog takes the pose as plain
// values, and only firmware wires the fusion's estimate into it.
#include "estimation/fusion/fusion_core.hpp"

std::size_t layer_probe() { return sizeof(estimation::fusion::FusionCore); }
