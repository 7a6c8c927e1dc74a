// The Embree plugin library: `embree` (accessibility cones) and `embree-rays` (visibility).
#include "vantage/Plugin.h"
#include "vantage/PluginLibrary.h"

namespace vantage::plugins {

PluginFactory embreeRaysFactory();
PluginFactory embreeConesFactory();

VANTAGE_PLUGINS("embree", embreeConesFactory(), embreeRaysFactory())

}  // namespace vantage::plugins
