// A file of the control layer that includes the fusion. It must not compile
// with a control library's include path: control and estimation stand side
// by side on hal, and only firmware wires one to the other.
#include "estimation/fusion/fusion_core.hpp"

std::size_t layer_probe() { return sizeof(estimation::fusion::FusionCore); }
