// `mesh-occt`: STEP (AP203, AP214, AP242) and IGES through OpenCASCADE. The B-rep is
// tessellated (BRepMesh, deflection configurable) and every triangle keeps the number of the
// B-rep face it came from: face N is the N-th distinct face met exploring the part's shape, the
// numbering OCCT's DRAW `explode` and FreeCAD's "FaceN" use. Per face the file's name and colour
// (where it has them), the surface type, the exact area and the file's entity are kept.
// Assemblies become one part per instance, placed, named by their path in the product structure.
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include <BRepAdaptor_Surface.hxx>
#include <BRepGProp.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <IGESCAFControl_Reader.hxx>
#include <IGESData_IGESEntity.hxx>
#include <IGESData_IGESModel.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <Poly_Triangulation.hxx>
#include <Quantity_Color.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <STEPControl_Reader.hxx>
#include <StepData_StepModel.hxx>
#include <StepRepr_RepresentationItem.hxx>
#include <Standard_Failure.hxx>
#include <TCollection_AsciiString.hxx>
#include <TCollection_HAsciiString.hxx>
#include <TDF_LabelSequence.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp.hxx>
#include <TopLoc_Location.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_ColorTool.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <XSControl_TransferReader.hxx>
#include <XSControl_WorkSession.hxx>

#include "vantage/Error.h"
#include "vantage/MeshLoader.h"
#include "vantage/PluginLibrary.h"

namespace fs = std::filesystem;

namespace vantage::plugins {
namespace {

std::string labelName(const TDF_Label& label) {
  Handle(TDataStd_Name) name;
  if (!label.FindAttribute(TDataStd_Name::GetID(), name)) return {};
  return TCollection_AsciiString(name->Get()).ToCString();
}

const char* surfaceName(GeomAbs_SurfaceType type) {
  switch (type) {
    case GeomAbs_Plane: return "plane";
    case GeomAbs_Cylinder: return "cylinder";
    case GeomAbs_Cone: return "cone";
    case GeomAbs_Sphere: return "sphere";
    case GeomAbs_Torus: return "torus";
    case GeomAbs_BezierSurface: return "bezier";
    case GeomAbs_BSplineSurface: return "bspline";
    case GeomAbs_SurfaceOfRevolution: return "revolution";
    case GeomAbs_SurfaceOfExtrusion: return "extrusion";
    case GeomAbs_OffsetSurface: return "offset";
    default: return "other";
  }
}

Isometry3 toIsometry(const gp_Trsf& t) {
  Isometry3 m = Isometry3::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.linear()(r, c) = t.Value(r + 1, c + 1);
    m.translation()(r) = t.Value(r + 1, 4);
  }
  return m;
}

class OcctLoader final : public MeshLoader {
 public:
  explicit OcctLoader(const ParamValues& p)
      : deflection_(p.getDouble("linear_deflection")),
        relative_(p.getBool("relative")),
        angleDeg_(p.getDouble("angular_deflection_deg")),
        weldRelative_(p.getDouble("weld_tolerance")) {}

  std::vector<std::string> extensions() const override { return {"step", "stp", "iges", "igs"}; }

  LoadedMesh load(const fs::path& file) const override {
    checkMeshFile(file, "a STEP or IGES file");
    std::string ext = file.extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".step" && ext != ".stp" && ext != ".iges" && ext != ".igs")
      throw InputError(file.string(), "mesh-occt reads STEP (.step, .stp) and IGES (.iges, .igs) files, not '" + ext + "'");
    const bool step = ext == ".step" || ext == ".stp";
    // OpenCASCADE's translators are big and meet files written by every CAD system there is: they
    // run in a child process, so that a crash or a loop on a malformed file is an InputError.
    // A very fine tessellation is the usual reason the reader runs out of time: say so.
    std::string slow;
    if (deflection_ < 1e-3 || angleDeg_ < 1) {
      std::ostringstream ss;
      ss << "the loader's tessellation is very fine (linear_deflection " << deflection_ << (relative_ ? " relative" : " mm")
         << ", angular_deflection_deg " << angleDeg_ << "; the defaults are 0.01 and 20): raise them";
      slow = ss.str();
    }
    return loadIsolated(file, "OpenCASCADE", [&] { return read(file, step); }, slow);
  }

 private:
  struct Raw {
    std::string name, product;
    Isometry3 placement = Isometry3::Identity();
    TriangleMesh mesh;
    std::vector<FaceInfo> faces;
  };

  LoadedMesh read(const fs::path& file, bool step) const {
    // The translators report on standard output; the job has its own report.
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
    try {
      Handle(TDocStd_Document) doc;
      XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
      Handle(XSControl_WorkSession) session;
      // The readers own the transfer records the face names come from: they live until the end.
      std::unique_ptr<STEPCAFControl_Reader> stepReader;
      std::unique_ptr<IGESCAFControl_Reader> igesReader;
      if (step) {
        auto& reader = stepReader = std::make_unique<STEPCAFControl_Reader>();
        reader->SetColorMode(true);
        reader->SetNameMode(true);
        if (reader->ReadFile(file.c_str()) != IFSelect_RetDone)
          throw InputError(file.string(), "not a readable STEP file (OpenCASCADE's STEP reader rejects it)");
        if (!reader->Transfer(doc)) throw InputError(file.string(), "the STEP file holds no shape OpenCASCADE can translate");
        session = reader->Reader().WS();
      } else {
        auto& reader = igesReader = std::make_unique<IGESCAFControl_Reader>();
        reader->SetColorMode(true);
        reader->SetNameMode(true);
        if (reader->ReadFile(file.c_str()) != IFSelect_RetDone)
          throw InputError(file.string(), "not a readable IGES file (OpenCASCADE's IGES reader rejects it)");
        if (!reader->Transfer(doc)) throw InputError(file.string(), "the IGES file holds no shape OpenCASCADE can translate");
        session = reader->WS();
      }
      Context cx{XCAFDoc_DocumentTool::ShapeTool(doc->Main()), XCAFDoc_DocumentTool::ColorTool(doc->Main()), session, step, {}, {}};
      TDF_LabelSequence roots;
      cx.shapes->GetFreeShapes(roots);
      std::vector<Raw> parts;
      // Parts are named by their path below the root (below the roots' names when there are several).
      for (Standard_Integer i = 1; i <= roots.Length(); ++i) {
        const TDF_Label& root = roots.Value(i);
        std::string name = labelName(root);
        if (name.empty()) name = "shape" + std::to_string(i);
        walk(cx, root, TopLoc_Location(), roots.Length() == 1 ? std::string() : name, std::nullopt, parts, file);
        if (roots.Length() == 1 && parts.size() == 1 && parts.front().name.empty()) parts.front().name = name;
      }
      return assemble(std::move(parts), cx, file);
    } catch (const Standard_Failure& e) {
      throw InputError(file.string(), std::string("OpenCASCADE failed on it: ") + e.GetMessageString());
    }
  }

  struct Context {
    Handle(XCAFDoc_ShapeTool) shapes;
    Handle(XCAFDoc_ColorTool) colours;
    Handle(XSControl_WorkSession) session;
    bool step;
    std::vector<std::string> warnings;
    std::size_t facesWithoutTriangles = 0;
  };

  std::optional<std::array<double, 3>> colourOf(Context& cx, const TDF_Label& label) const {
    Quantity_Color c;
    if (cx.colours->GetColor(label, XCAFDoc_ColorSurf, c) || cx.colours->GetColor(label, XCAFDoc_ColorGen, c)) return rgb(c);
    return std::nullopt;
  }
  std::optional<std::array<double, 3>> colourOf(Context& cx, const TopoDS_Shape& shape) const {
    Quantity_Color c;
    if (cx.colours->GetColor(shape, XCAFDoc_ColorSurf, c) || cx.colours->GetColor(shape, XCAFDoc_ColorGen, c)) return rgb(c);
    return std::nullopt;
  }
  static std::array<double, 3> rgb(const Quantity_Color& c) {
    // The values as the file writes them (sRGB), not OCCT's linear ones.
    Standard_Real r = 0, g = 0, b = 0;
    c.Values(r, g, b, Quantity_TOC_sRGB);
    return {r, g, b};
  }

  void walk(Context& cx, const TDF_Label& label, const TopLoc_Location& location, const std::string& path,
            std::optional<std::array<double, 3>> colour, std::vector<Raw>& parts, const fs::path& file) const {
    if (auto own = colourOf(cx, label)) colour = own;
    if (XCAFDoc_ShapeTool::IsAssembly(label)) {
      TDF_LabelSequence components;
      XCAFDoc_ShapeTool::GetComponents(label, components);
      std::map<std::string, int> seen;
      for (Standard_Integer i = 1; i <= components.Length(); ++i) {
        const TDF_Label& c = components.Value(i);
        TDF_Label referred;
        if (!XCAFDoc_ShapeTool::GetReferredShape(c, referred)) continue;
        std::string name = labelName(c);
        if (name.empty()) name = labelName(referred);
        if (name.empty()) name = "component" + std::to_string(i);
        if (const int n = ++seen[name]; n > 1) name += "#" + std::to_string(n);
        std::optional<std::array<double, 3>> inherited = colour;
        if (auto own = colourOf(cx, c)) inherited = own;
        walk(cx, referred, location * XCAFDoc_ShapeTool::GetLocation(c), path.empty() ? name : path + "/" + name, inherited,
             parts, file);
      }
      return;
    }
    const TopoDS_Shape shape = XCAFDoc_ShapeTool::GetShape(label);
    if (shape.IsNull()) return;
    // Mesh once per shape: instances share the triangulation stored on it.
    BRepMesh_IncrementalMesh mesher(shape, deflection_, relative_, angleDeg_ * M_PI / 180.0, false);
    Raw part;
    part.name = path;
    part.product = labelName(label);
    part.placement = toIsometry(location.Transformation());
    TopTools_IndexedMapOfShape faceMap;
    TopExp::MapShapes(shape, TopAbs_FACE, faceMap);
    // Face ids start at 0, as for every loader: the id is the map's index minus one (OCCT's
    // explode and FreeCAD's FaceN count from 1, so FaceN is face N - 1).
    for (Standard_Integer i = 1; i <= faceMap.Extent(); ++i) {
      const TopoDS_Face face = TopoDS::Face(faceMap(i));
      const int id = i - 1;
      FaceInfo info;
      info.id = id;
      GProp_GProps props;
      BRepGProp::SurfaceProperties(face, props);
      info.area = props.Mass();
      info.surface = surfaceName(BRepAdaptor_Surface(face, false).GetType());
      info.colour = colourOf(cx, face);
      if (!info.colour) info.colour = colour;
      describeEntity(cx, face, info);
      part.faces.push_back(info);

      TopLoc_Location faceLocation;
      const Handle(Poly_Triangulation) triangulation = BRep_Tool::Triangulation(face, faceLocation);
      if (triangulation.IsNull() || triangulation->NbTriangles() == 0) {
        ++cx.facesWithoutTriangles;
        continue;
      }
      const gp_Trsf trsf = (location * faceLocation).Transformation();
      const bool flip = (face.Orientation() == TopAbs_REVERSED) != trsf.IsNegative();
      const int offset = static_cast<int>(part.mesh.vertices.size());
      for (Standard_Integer n = 1; n <= triangulation->NbNodes(); ++n) {
        const gp_Pnt p = triangulation->Node(n).Transformed(trsf);
        const Vec3 q(p.X(), p.Y(), p.Z());
        if (!q.allFinite()) throw InputError(file.string(), "face " + std::to_string(id) + " of " + path + " has a NaN or infinite point");
        part.mesh.vertices.push_back(q);
      }
      for (Standard_Integer t = 1; t <= triangulation->NbTriangles(); ++t) {
        Standard_Integer a = 0, b = 0, c = 0;
        triangulation->Triangle(t).Get(a, b, c);
        if (flip) std::swap(b, c);
        part.mesh.triangles.emplace_back(offset + a - 1, offset + b - 1, offset + c - 1);
        part.mesh.faceIds.push_back(id);
      }
    }
    if (part.mesh.triangles.empty()) {
      cx.warnings.push_back(path + " has no faces to tessellate (a wireframe or an empty shape): left out");
      return;
    }
    parts.push_back(std::move(part));
  }

  /// The face's name and number in the file, from the entity it was translated from.
  static void describeEntity(Context& cx, const TopoDS_Face& face, FaceInfo& info) {
    const Handle(XSControl_TransferReader) transfer = cx.session->TransferReader();
    if (transfer.IsNull()) return;
    Handle(Standard_Transient) entity = transfer->EntityFromShapeResult(face, 1);
    if (entity.IsNull()) entity = transfer->EntityFromShapeResult(face, 3);
    if (entity.IsNull()) return;
    if (cx.step) {
      if (auto item = Handle(StepRepr_RepresentationItem)::DownCast(entity); !item.IsNull() && !item->Name().IsNull())
        info.name = item->Name()->ToCString();
      if (auto model = Handle(StepData_StepModel)::DownCast(cx.session->Model()); !model.IsNull())
        if (const Standard_Integer id = model->IdentLabel(entity); id > 0) info.entity = "#" + std::to_string(id);
    } else {
      if (auto item = Handle(IGESData_IGESEntity)::DownCast(entity); !item.IsNull()) {
        if (item->HasName()) info.name = item->NameValue()->ToCString();
        if (auto model = Handle(IGESData_IGESModel)::DownCast(cx.session->Model()); !model.IsNull())
          info.entity = "D" + std::to_string(model->DNum(item));
      }
    }
  }

  LoadedMesh assemble(std::vector<Raw> parts, Context& cx, const fs::path& file) const {
    if (parts.empty()) throw InputError(file.string(), "the file holds no faces to tessellate");
    Box3 box;
    for (const auto& p : parts) box.extend(p.mesh.bounds());
    const double tol = weldRelative_ * box.diagonal().norm();
    LoadedMesh out;
    auto& d = out.diagnostics;
    for (auto& p : parts) {
      // Each part is cleaned on its own: touching parts keep their own, coincident, triangles.
      MeshDiagnostics pd;
      pd.inputTriangles = p.mesh.triangles.size();
      pd.inputVertices = p.mesh.vertices.size();
      TriangleMesh clean = cleanMesh(p.mesh, tol, pd, file.string());
      d.inputTriangles += pd.inputTriangles;
      d.inputVertices += pd.inputVertices;
      d.weldedVertices += pd.weldedVertices;
      d.degenerateRemoved += pd.degenerateRemoved;
      d.duplicateRemoved += pd.duplicateRemoved;
      MeshPart mp{p.name, p.product, p.placement, out.mesh.triangles.size(), clean.triangles.size(), std::move(p.faces)};
      out.mesh.append(clean);
      out.parts.push_back(std::move(mp));
    }
    analyseEdges(out.mesh, d);
    d.signedVolume = signedVolume(out.mesh);
    d.faceIdSource = "b-rep";
    int faces = 0;
    for (const auto& p : out.parts) faces += static_cast<int>(p.faces.size());
    d.faces = faces;
    addDefectWarnings(d);
    if (cx.facesWithoutTriangles)
      d.warnings.push_back(std::to_string(cx.facesWithoutTriangles) + " faces could not be tessellated and are missing");
    for (auto& w : cx.warnings) d.warnings.push_back(std::move(w));
    if (out.parts.size() == 1) {
      out.faces = std::move(out.parts.front().faces);
      out.parts.clear();
    }
    return out;
  }

  double deflection_;
  bool relative_;
  double angleDeg_;
  double weldRelative_;
};

}  // namespace

VANTAGE_PLUGINS("mesh-occt",
    factoryOf<MeshLoader>(
        "mesh-occt", "1.0.0",
        "STEP (AP203/AP214/AP242) and IGES through OpenCASCADE: B-rep faces kept as face ids (1..N per "
        "part, in the shape's order), with the file's face names and colours, surface types and exact "
        "areas; assemblies load as one body per part instance, placed.",
        {ParamSpec::real("linear_deflection", 0.01, 1e-6, 1e6,
                         "largest distance between the tessellation and the surface: a fraction of each "
                         "edge's size when relative, else in the file's units"),
         ParamSpec::boolean("relative", true, "linear_deflection is relative to each edge's size"),
         ParamSpec::real("angular_deflection_deg", 20.0, 0.1, 90.0,
                         "largest angle between neighbouring facets of a curved face", "deg"),
         ParamSpec::real("weld_tolerance", 1e-6, 0, 1e-2,
                         "vertices of one part closer than this times the file's bounding-box diagonal are merged")},
        [](const ParamValues& p) { return new OcctLoader(p); }))

}  // namespace vantage::plugins
