// The Embree plugin library: `embree` (accessibility cones) and `embree-rays` (visibility).
#include "vantage/Plugin.h"
#include "vantage/PluginLibrary.h"

namespace vantage::plugins {

PluginFactory embreeRaysFactory();
PluginFactory embreeConesFactory();

namespace {
const PluginManifest& manifest() {
  static const PluginManifest m{"embree", {embreeConesFactory(), embreeRaysFactory()}};
  return m;
}
}  // namespace

}  // namespace vantage::plugins

VANTAGE_PLUGIN_LIBRARY(vantage::plugins::manifest)
