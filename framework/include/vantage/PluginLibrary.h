#pragma once
// What a plugin library exports, and the build record the host checks before it touches a C++
// type of the library. Include this header in the one source file of a plugin library that uses
// VANTAGE_PLUGIN_LIBRARY.
//
// A plugin library (a MODULE named vantage_plugin_<name>.so) exports three C symbols:
//   int vantage_plugin_abi;                                   must equal kAbiVersion
//   vantage::abi::BuildRecord vantage_plugin_build;           how it was built (C layout)
//   const vantage::PluginManifest* vantage_plugin_manifest(); its factories
// The record holds the C++ standard library and its string ABI, Eigen's static
// alignment (which -march changes: -mavx makes an Isometry3 32-byte aligned) and the size,
// alignment and member offsets of every vocabulary type that crosses the boundary, each as the
// plugin's translation unit saw it. The host compares them with its own and refuses a library
// that differs, naming what differs (docs/plugins.md, "ABI").
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <iterator>

#include "vantage/Accessibility.h"
#include "vantage/Approach.h"
#include "vantage/BentProbe.h"
#include "vantage/Cone.h"
#include "vantage/Exporter.h"
#include "vantage/FaceBound.h"
#include "vantage/Feature.h"
#include "vantage/Mesh.h"
#include "vantage/MeshLoader.h"
#include "vantage/ObservationSpace.h"
#include "vantage/Plugin.h"
#include "vantage/Probe.h"
#include "vantage/Scene.h"
#include "vantage/SetCover.h"
#include "vantage/Solid.h"
#include "vantage/Termination.h"
#include "vantage/TriangleTree.h"
#include "vantage/Visibility.h"

namespace vantage::abi {

/// One vocabulary type as a translation unit sees it. Plain C layout: read across the boundary.
struct TypeLayout {
  const char* name;
  std::uint64_t size;
  std::uint64_t align;
  std::uint64_t members;  ///< FNV-1a hash of its listed members' offsets (0 when none are listed)
};

/// How a library was built. Plain C layout; `recordSize` first, so a later host can read an
/// earlier record's fields.
struct BuildRecord {
  std::uint32_t recordSize;
  std::int32_t abi;             ///< kAbiVersion
  std::int32_t cxxAbi;          ///< __GXX_ABI_VERSION (for messages: clang always says 1002, GCC its own)
  std::int32_t stdlib;          ///< the C++ standard library: 1 libstdc++, 2 libc++, 0 another
  std::int32_t stringAbi;       ///< _GLIBCXX_USE_CXX11_ABI (1: the C++11 std::string), -1 outside libstdc++
  std::int32_t eigenAlign;      ///< EIGEN_MAX_STATIC_ALIGN_BYTES
  std::int32_t eigenVersion;    ///< EIGEN_WORLD_VERSION * 10000 + EIGEN_MAJOR_VERSION * 100 + EIGEN_MINOR_VERSION
  const char* compiler;         ///< __VERSION__
  const TypeLayout* types;
  std::uint32_t typeCount;
};

constexpr std::uint64_t hashOffsets(std::initializer_list<std::size_t> offsets) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t o : offsets)
    for (int byte = 0; byte < 8; ++byte) {
      h ^= (static_cast<std::uint64_t>(o) >> (8 * byte)) & 0xffu;
      h *= 0x100000001b3ull;
    }
  return h;
}

#if defined(_GLIBCXX_USE_CXX11_ABI)
inline constexpr int kStringAbi = _GLIBCXX_USE_CXX11_ABI;
#else
inline constexpr int kStringAbi = -1;
#endif
#if defined(_LIBCPP_VERSION)
inline constexpr int kStdlib = 2;
#elif defined(__GLIBCXX__)
inline constexpr int kStdlib = 1;
#else
inline constexpr int kStdlib = 0;
#endif
#if defined(__clang__)
inline constexpr const char* kCompiler = "clang " __clang_version__;
#elif defined(__GNUC__)
inline constexpr const char* kCompiler = "GCC " __VERSION__;
#else
inline constexpr const char* kCompiler = __VERSION__;
#endif
#if defined(__GXX_ABI_VERSION)
inline constexpr int kCxxAbi = __GXX_ABI_VERSION;
#else
inline constexpr int kCxxAbi = 0;
#endif

}  // namespace vantage::abi

// VANTAGE_ABI_TYPE(T, m...): T's layout with the offsets of members m... (at most 12).
#define VANTAGE_ABI_O1_(T, a) offsetof(T, a)
#define VANTAGE_ABI_O2_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O1_(T, __VA_ARGS__)
#define VANTAGE_ABI_O3_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O2_(T, __VA_ARGS__)
#define VANTAGE_ABI_O4_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O3_(T, __VA_ARGS__)
#define VANTAGE_ABI_O5_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O4_(T, __VA_ARGS__)
#define VANTAGE_ABI_O6_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O5_(T, __VA_ARGS__)
#define VANTAGE_ABI_O7_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O6_(T, __VA_ARGS__)
#define VANTAGE_ABI_O8_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O7_(T, __VA_ARGS__)
#define VANTAGE_ABI_O9_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O8_(T, __VA_ARGS__)
#define VANTAGE_ABI_O10_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O9_(T, __VA_ARGS__)
#define VANTAGE_ABI_O11_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O10_(T, __VA_ARGS__)
#define VANTAGE_ABI_O12_(T, a, ...) offsetof(T, a), VANTAGE_ABI_O11_(T, __VA_ARGS__)
#define VANTAGE_ABI_PICK_(_1, _2, _3, _4, _5, _6, _7, _8, _9, _10, _11, _12, N, ...) N
#define VANTAGE_ABI_TYPE(T, ...)                                                                                     \
  ::vantage::abi::TypeLayout {                                                                                       \
    #T, sizeof(T), alignof(T),                                                                                       \
        ::vantage::abi::hashOffsets({VANTAGE_ABI_PICK_(__VA_ARGS__, VANTAGE_ABI_O12_, VANTAGE_ABI_O11_, VANTAGE_ABI_O10_, \
                                                       VANTAGE_ABI_O9_, VANTAGE_ABI_O8_, VANTAGE_ABI_O7_, VANTAGE_ABI_O6_,  \
                                                       VANTAGE_ABI_O5_, VANTAGE_ABI_O4_, VANTAGE_ABI_O3_, VANTAGE_ABI_O2_,  \
                                                       VANTAGE_ABI_O1_)(T, __VA_ARGS__)})                               \
  }
#define VANTAGE_ABI_OPAQUE(T) ::vantage::abi::TypeLayout{#T, sizeof(T), alignof(T), 0}

namespace vantage::abi {

// offsetof on types that are not standard-layout (members of class type with constructors) is
// conditionally supported; GCC and clang support it and warn.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Winvalid-offsetof"
/// The vocabulary types that cross the boundary, in this translation unit's layout. A namespace
/// scope constexpr variable has internal linkage: each library keeps its own table, which
/// another library's copy cannot interpose.
constexpr TypeLayout kTypes[] = {
    VANTAGE_ABI_OPAQUE(std::string),
    VANTAGE_ABI_OPAQUE(nlohmann::json),
    VANTAGE_ABI_OPAQUE(boost::dynamic_bitset<>),
    VANTAGE_ABI_OPAQUE(ConePtr),
    VANTAGE_ABI_OPAQUE(Vec3),
    VANTAGE_ABI_OPAQUE(Vec3i),
    VANTAGE_ABI_OPAQUE(Mat3),
    VANTAGE_ABI_OPAQUE(Isometry3),
    VANTAGE_ABI_OPAQUE(Box3),
    VANTAGE_ABI_OPAQUE(ParamValue),
    VANTAGE_ABI_TYPE(ParamSpec, name, type, defaultValue, description, min, max, allowInfinity, choices, unit),
    VANTAGE_ABI_OPAQUE(ParamValues),
    VANTAGE_ABI_OPAQUE(Object),
    VANTAGE_ABI_OPAQUE(Plugin),
    VANTAGE_ABI_TYPE(PluginFactory, kind, name, interfaceId, version, description, parameters, create),
    VANTAGE_ABI_TYPE(PluginManifest, library, factories),
    VANTAGE_ABI_OPAQUE(Termination),
    VANTAGE_ABI_OPAQUE(Error),
    VANTAGE_ABI_OPAQUE(CubeBitmap),
    VANTAGE_ABI_TYPE(TriangleMesh, vertices, triangles, faceIds),
    VANTAGE_ABI_TYPE(FaceInfo, id, name, colour, surface, area, entity),
    VANTAGE_ABI_TYPE(MeshDiagnostics, inputTriangles, inputVertices, weldedVertices, degenerateRemoved, duplicateRemoved,
                     openEdges, nonManifoldEdges, inconsistentEdges, faces, faceIdSource, signedVolume, warnings),
    VANTAGE_ABI_TYPE(MeshPart, name, product, placement, firstTriangle, triangles, faces),
    VANTAGE_ABI_TYPE(LoadedMesh, mesh, diagnostics, faces, parts),
    VANTAGE_ABI_TYPE(SolidPrimitive, kind, pose, size),
    VANTAGE_ABI_TYPE(Body, name, role, mesh, transform, source, solid, diagnostics, faces),
    VANTAGE_ABI_TYPE(Scene, bodies),
    VANTAGE_ABI_TYPE(ObstacleSet, bodies),
    VANTAGE_ABI_TYPE(SurfacePoint, position, normal, face),
    VANTAGE_ABI_TYPE(Feature, name, body, face, points),
    VANTAGE_ABI_TYPE(FaceSamplingOptions, samples, inset, seed),
    VANTAGE_ABI_TYPE(Segment, near, far, radius),
    VANTAGE_ABI_TYPE(AccessibilityCapabilities, exact, policies, truncated, dilated, threadSafe, batched, faces,
                     coneRepresentation, resolution),
    VANTAGE_ABI_TYPE(AccessibilityQuery, points, segment),
    VANTAGE_ABI_TYPE(FaceRegion, name, triangles),
    VANTAGE_ABI_TYPE(FaceQuery, faces, segment),
    VANTAGE_ABI_TYPE(ProbePrimitive, shape, part, from, to, radius),
    VANTAGE_ABI_TYPE(ProbeState, setupDirection, tipDirection, indexed, headA, headB),
    VANTAGE_ABI_TYPE(FeatureAccessibility, gac, wgac, pointCones, points, tipCone, tipSamples, extra),
    VANTAGE_ABI_OPAQUE(ProbeContext),
    VANTAGE_ABI_TYPE(ApproachRequest, scene, probe, state, point, normal, start),
    VANTAGE_ABI_TYPE(ApproachResult, status, path, retract, length, planner, reason),
    VANTAGE_ABI_TYPE(ApproachObstacle, body, role, model),
    VANTAGE_ABI_TYPE(SideConstraint, terms, lower),
    VANTAGE_ABI_TYPE(SetCoverProblem, columns, rows, costs, groups, groupCosts, constraints),
    VANTAGE_ABI_TYPE(SetCoverResult, status, chosen, cost, lowerBound, note),
    VANTAGE_ABI_TYPE(SetCoverCapabilities, exact, weighted, grouped, constrained),
    VANTAGE_ABI_TYPE(MeasurementTarget, name, point, normal, acceptanceDeg, body),
    VANTAGE_ABI_TYPE(VisibilityProblem, obstacles, targets, positions, minRange, maxRange, clearance),
    VANTAGE_ABI_TYPE(VisibilityMatrix, targets, rows, segmentsTested),
    VANTAGE_ABI_TYPE(VisibilityCapabilities, exact, threadSafe, parallel, tolerance),
    VANTAGE_ABI_TYPE(ObservationSpace, kind, center, radius, box, points, floor, floorZ, minHeight, maxHeight),
    VANTAGE_ABI_TYPE(facebound::Covering, points, radius, spacing),
    VANTAGE_ABI_TYPE(bent::Geometry, tipLength, offset, ramRadius, stylusRadius, stylusLength, extensionRadius, samples,
                     depthResolution, batch),
    VANTAGE_ABI_TYPE(bent::Lattice, aMin, aMax, bMin, bMax, step),
    VANTAGE_ABI_OPAQUE(RamDepthMap),
    VANTAGE_ABI_OPAQUE(bent::SegmentIndex),
    VANTAGE_ABI_OPAQUE(TriangleTree),
    VANTAGE_ABI_OPAQUE(solid::SolidIndex),
};
#pragma GCC diagnostic pop

/// This translation unit's build record.
constexpr BuildRecord kBuild = {sizeof(BuildRecord),
                                kAbiVersion,
                                kCxxAbi,
                                kStdlib,
                                kStringAbi,
                                EIGEN_MAX_STATIC_ALIGN_BYTES,
                                EIGEN_WORLD_VERSION * 10000 + EIGEN_MAJOR_VERSION * 100 + EIGEN_MINOR_VERSION,
                                kCompiler,
                                kTypes,
                                static_cast<std::uint32_t>(std::size(kTypes))};

/// Why a library with `theirs` cannot be used by a host with `ours`, in words naming each
/// difference (the C++ standard library, its string ABI, Eigen's alignment, the types whose
/// layout differs; GCC and clang builds that agree on those work together),
/// or empty when they agree. `theirs` is only read up to its recordSize.
std::string compare(const BuildRecord& ours, const BuildRecord& theirs);

}  // namespace vantage::abi

/// Defines the exported symbols of a plugin library from its manifest function. Use once per
/// library, at global scope, in a source file that includes this header:
///   VANTAGE_PLUGIN_LIBRARY(manifestFunction)
/// where manifestFunction is `const vantage::PluginManifest& f()`. VANTAGE_PLUGINS below writes
/// the function too, and is what a plugin library normally uses.
#define VANTAGE_PLUGIN_LIBRARY(manifestFunction)                                          \
  extern "C" __attribute__((visibility("default"))) const int vantage_plugin_abi =        \
      ::vantage::kAbiVersion;                                                             \
  extern "C" __attribute__((visibility("default"))) const ::vantage::abi::BuildRecord     \
      vantage_plugin_build = ::vantage::abi::kBuild;                                      \
  extern "C" __attribute__((visibility("default"))) const ::vantage::PluginManifest*      \
  vantage_plugin_manifest() {                                                             \
    return &manifestFunction();                                                           \
  }

/// Defines a plugin library: its name and its factories (factoryOf<Interface>(...), one per
/// plugin), made once, on the host's first call, and the exported symbols. Use once per library,
/// in a source file that includes this header, at namespace scope outside any unnamed namespace
/// (the factories are read where the macro stands, so the plugins' classes need no qualification):
///   namespace my::plugins {
///   namespace { class MyProbe : public vantage::ProbeModel { ... }; }
///   VANTAGE_PLUGINS("my-probes",
///                   factoryOf<ProbeModel>("my-probe", "1.0.0", "what it models", {...},
///                                         [](const ParamValues& p) { return new MyProbe(p); }))
///   }  // namespace my::plugins
#define VANTAGE_PLUGINS(library, ...)                                                     \
  static const ::vantage::PluginManifest& vantage_plugins_manifest_() {                   \
    static const ::vantage::PluginManifest m{library, {__VA_ARGS__}};                     \
    return m;                                                                             \
  }                                                                                       \
  VANTAGE_PLUGIN_LIBRARY(vantage_plugins_manifest_)
