// The viewer: PCL visualization + VTK behind the facade of viewer.hpp. The only file of terramap
// that includes pcl/visualization or VTK; built as the module libterramap_viewer.so.
#include "terramap/viewer/viewer.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/visualization/interactor_style.h>
#include <pcl/visualization/pcl_visualizer.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkMapper.h>
#include <vtkObjectFactory.h>
#include <vtkPNGWriter.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iostream>
#include <stdexcept>

// Xlib, declared by hand: its header's macros (None, Status, Bool) clash with PCL and VTK.
extern "C" {
struct _XDisplay;
_XDisplay* XOpenDisplay(const char*);
int XCloseDisplay(_XDisplay*);
}

namespace terramap::viewer {

namespace {

/// Keeps VTK from aborting the process without an X server (VTK's X render window calls abort()
/// when it cannot open the display). The connection stays open while the viewer runs: an X server
/// (Xvfb) resets when its last client disconnects, and a connection opened during that reset fails.
class DisplayGuard {
 public:
  explicit DisplayGuard(bool offscreen) {
    const char* d = std::getenv("DISPLAY");
    if (!d || !*d)
      throw std::runtime_error(offscreen ? "no X display (DISPLAY is unset); run under xvfb-run -a for --screenshot"
                                         : "no X display (DISPLAY is unset); the viewer window needs one");
    x_ = XOpenDisplay(d);
    if (!x_) throw std::runtime_error(std::string("cannot open the X display '") + d + "'");
  }
  ~DisplayGuard() { XCloseDisplay(x_); }
  DisplayGuard(const DisplayGuard&) = delete;
  DisplayGuard& operator=(const DisplayGuard&) = delete;

 private:
  _XDisplay* x_ = nullptr;
};

/// PCL's interactor style with terramap's keys in front: a key handled by on_key never reaches
/// PCL (so p and w keep the meanings of terramap view); every other key does.
class TerramapStyle : public pcl::visualization::PCLVisualizerInteractorStyle {
 public:
  static TerramapStyle* New();
  vtkTypeMacro(TerramapStyle, pcl::visualization::PCLVisualizerInteractorStyle)
  std::function<bool(const std::string&)> on_key;

  void OnKeyDown() override {
    vtkRenderWindowInteractor* rwi = this->Interactor;
    if (on_key && rwi && !rwi->GetControlKey() && !rwi->GetAltKey()) {
      const char* sym = rwi->GetKeySym();
      if (sym && on_key(sym)) return;
    }
    Superclass::OnKeyDown();
  }
};
vtkStandardNewMacro(TerramapStyle);

vtkSmartPointer<vtkPolyData> meshPolyData(const MeshLayer& m) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetNumberOfPoints(vtkIdType(m.vertices.size()));
  for (size_t i = 0; i < m.vertices.size(); ++i)
    pts->SetPoint(vtkIdType(i), m.vertices[i][0], m.vertices[i][1], m.vertices[i][2]);
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  for (const auto& t : m.triangles) {
    const vtkIdType ids[3] = {vtkIdType(t[0]), vtkIdType(t[1]), vtkIdType(t[2])};
    polys->InsertNextCell(3, ids);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetPolys(polys);
  return pd;
}

vtkSmartPointer<vtkPolyData> trajectoryPolyData(const TrajectoryLayer& t) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  auto add = [&](const Vec3& v) { return pts->InsertNextPoint(v[0], v[1], v[2]); };
  if (t.path.size() >= 2) {
    std::vector<vtkIdType> ids;
    for (const Vec3& v : t.path) ids.push_back(add(v));
    lines->InsertNextCell(vtkIdType(ids.size()), ids.data());
  }
  for (const Frustum& f : t.frustums) {
    const vtkIdType a = add(f.apex);
    vtkIdType c[4];
    for (int k = 0; k < 4; ++k) c[k] = add(f.corners[size_t(k)]);
    for (int k = 0; k < 4; ++k) {
      const vtkIdType e1[2] = {a, c[k]};
      lines->InsertNextCell(2, e1);
      const vtkIdType e2[2] = {c[k], c[(k + 1) % 4]};
      lines->InsertNextCell(2, e2);
    }
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetLines(lines);
  return pd;
}

/// A scene shown in a PCLVisualizer: the layers as actors, and the state the keys change.
class SceneView {
 public:
  SceneView(pcl::visualization::PCLVisualizer& v, const ViewerScene& s, const ViewOptions& o)
      : v_(v), s_(s), o_(o) {
    ren_ = v_.getRendererCollection()->GetFirstRenderer();
    v_.setBackgroundColor(0.07, 0.08, 0.10);
    v_.setShowFPS(false);
    if (!s_.available[int(o_.color_by)]) o_.color_by = firstAvailable();
    addClouds();
    addMeshes();
    addTrajectories();
    buildLegend();
    applyCamera();
    initial_camera_ = o_.camera;
  }

  void applyCamera() {
    vtkCamera* cam = ren_->GetActiveCamera();
    cam->SetPosition(o_.camera.eye[0], o_.camera.eye[1], o_.camera.eye[2]);
    cam->SetFocalPoint(o_.camera.at[0], o_.camera.at[1], o_.camera.at[2]);
    cam->SetViewUp(o_.camera.up[0], o_.camera.up[1], o_.camera.up[2]);
    cam->SetViewAngle(o_.camera.fovy_deg);
    cam->OrthogonalizeViewUp();
    if (o_.camera.clip_near > 0 && o_.camera.clip_far > o_.camera.clip_near)
      cam->SetClippingRange(o_.camera.clip_near, o_.camera.clip_far);
    else
      ren_->ResetCameraClippingRange();
  }

  /// A key of terramap view; false lets PCL handle it.
  bool key(const std::string& k) {
    if (k.size() == 1 && k[0] >= '1' && k[0] <= '4') {
      const ColorBy c = ColorBy(k[0] - '1');
      if (!s_.available[int(c)]) {
        std::fprintf(stderr, "terramap view: no %s in the input; colouring unchanged\n",
                     c == ColorBy::kIntensity ? "intensity" : c == ColorBy::kHeight ? "points" : "labels");
        return true;
      }
      o_.color_by = c;
      recolor();
      buildLegend();
    } else if (k == "t" || k == "T") {
      o_.show_meshes = !o_.show_meshes;
      for (auto& a : mesh_actors_) a->SetVisibility(o_.show_meshes);
      buildLegend();
    } else if (k == "w" || k == "W") {
      o_.wireframe = !o_.wireframe;
      for (auto& a : mesh_actors_) styleMesh(a);
    } else if (k == "p" || k == "P") {
      o_.show_trajectories = !o_.show_trajectories;
      for (auto& a : traj_actors_) a->SetVisibility(o_.show_trajectories);
      buildLegend();
    } else if (k == "l" || k == "L") {
      o_.show_legend = !o_.show_legend;
      for (auto& a : legend_actors_) a->SetVisibility(o_.show_legend);
    } else if (k == "h" || k == "H") {
      std::fputs(help_.c_str(), stdout);
      std::fflush(stdout);
      return true;
    } else if (k == "c" || k == "C") {
      printCamera();
      return true;
    } else if (k == "r" || k == "R") {
      o_.camera = initial_camera_;
      applyCamera();
    } else {
      return false;
    }
    v_.getRenderWindow()->Render();
    return true;
  }

  /// The current camera in both --camera syntaxes.
  void printCamera() const {
    vtkCamera* cam = ren_->GetActiveCamera();
    double clip[2], f[3], p[3], u[3];
    cam->GetClippingRange(clip);
    cam->GetFocalPoint(f);
    cam->GetPosition(p);
    cam->GetViewUp(u);
    const int* size = v_.getRenderWindow()->GetSize();
    const int* pos = v_.getRenderWindow()->GetPosition();
    std::printf("--camera=%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", p[0], p[1], p[2], f[0], f[1], f[2], u[0],
                u[1], u[2]);
    std::printf("--camera=%.6g,%.6g/%.6g,%.6g,%.6g/%.6g,%.6g,%.6g/%.6g,%.6g,%.6g/%.6g/%d,%d/%d,%d\n", clip[0], clip[1],
                f[0], f[1], f[2], p[0], p[1], p[2], u[0], u[1], u[2], cam->GetViewAngle() * M_PI / 180.0, size[0],
                size[1], pos[0], pos[1]);
    std::fflush(stdout);
  }

  void setHelp(std::string h) { help_ = std::move(h); }

 private:
  ColorBy firstAvailable() const {
    for (int m = 0; m < kColorModes; ++m)
      if (s_.available[m]) return ColorBy(m);
    return ColorBy::kHeight;
  }

  static std::string cloudId(size_t i) { return "cloud" + std::to_string(i); }

  void fill(size_t i) {
    const PointLayer& L = s_.clouds[i];
    auto& c = *clouds_[i];
    const auto& col = L.colors[int(o_.color_by)];
    for (size_t k = 0; k < L.xyz.size(); ++k) {
      pcl::PointXYZRGB& p = c.points[k];
      const Rgb rgb = k < col.size() ? col[k] : Rgb{{200, 200, 200}};
      p.r = rgb[0];
      p.g = rgb[1];
      p.b = rgb[2];
    }
  }

  void addClouds() {
    for (size_t i = 0; i < s_.clouds.size(); ++i) {
      const PointLayer& L = s_.clouds[i];
      pcl::PointCloud<pcl::PointXYZRGB>::Ptr c(new pcl::PointCloud<pcl::PointXYZRGB>);
      c->points.resize(L.xyz.size());
      c->width = uint32_t(L.xyz.size());
      c->height = 1;
      c->is_dense = true;
      for (size_t k = 0; k < L.xyz.size(); ++k) {
        c->points[k].x = L.xyz[k][0];
        c->points[k].y = L.xyz[k][1];
        c->points[k].z = L.xyz[k][2];
      }
      clouds_.push_back(c);
      fill(i);
      pcl::visualization::PointCloudColorHandlerRGBField<pcl::PointXYZRGB> h(c);
      v_.addPointCloud<pcl::PointXYZRGB>(c, h, cloudId(i));
      v_.setPointCloudRenderingProperties(pcl::visualization::PCL_VISUALIZER_POINT_SIZE, o_.point_size, cloudId(i));
    }
  }

  void recolor() {
    for (size_t i = 0; i < clouds_.size(); ++i) {
      fill(i);
      pcl::visualization::PointCloudColorHandlerRGBField<pcl::PointXYZRGB> h(clouds_[i]);
      v_.updatePointCloud<pcl::PointXYZRGB>(clouds_[i], h, cloudId(i));
    }
  }

  void styleMesh(vtkActor* a) {
    vtkProperty* p = a->GetProperty();
    if (o_.wireframe) {
      p->SetRepresentationToWireframe();
      p->EdgeVisibilityOff();
      p->SetOpacity(1.0);
      p->SetLineWidth(1.5f);
      p->LightingOff();
    } else {
      p->SetRepresentationToSurface();
      p->EdgeVisibilityOn();
      p->SetEdgeColor(0.45, 0.38, 0.22);
      p->SetLineWidth(1.0f);
      p->SetOpacity(0.6);
      p->LightingOn();
    }
  }

  void addMeshes() {
    for (const MeshLayer& m : s_.meshes) {
      auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
      mapper->SetInputData(meshPolyData(m));
      mapper->ScalarVisibilityOff();
      // Drawn in front of the coincident ground points it was built from.
      mapper->SetResolveCoincidentTopologyToPolygonOffset();
      mapper->SetRelativeCoincidentTopologyPolygonOffsetParameters(-1.5, -4.0);
      mapper->SetRelativeCoincidentTopologyLineOffsetParameters(-1.5, -4.0);
      auto actor = vtkSmartPointer<vtkActor>::New();
      actor->SetMapper(mapper);
      actor->GetProperty()->SetColor(m.rgb[0] / 255.0, m.rgb[1] / 255.0, m.rgb[2] / 255.0);
      actor->GetProperty()->SetAmbient(0.55);
      actor->GetProperty()->SetDiffuse(0.55);
      styleMesh(actor);
      actor->SetVisibility(o_.show_meshes);
      ren_->AddActor(actor);
      mesh_actors_.push_back(actor);
    }
  }

  void addTrajectories() {
    for (const TrajectoryLayer& t : s_.trajectories) {
      auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
      mapper->SetInputData(trajectoryPolyData(t));
      mapper->ScalarVisibilityOff();
      auto actor = vtkSmartPointer<vtkActor>::New();
      actor->SetMapper(mapper);
      actor->GetProperty()->SetColor(t.rgb[0] / 255.0, t.rgb[1] / 255.0, t.rgb[2] / 255.0);
      actor->GetProperty()->SetLineWidth(2.5f);
      actor->GetProperty()->LightingOff();
      actor->SetVisibility(o_.show_trajectories);
      ren_->AddActor(actor);
      traj_actors_.push_back(actor);
    }
  }

  vtkSmartPointer<vtkTextActor> text(const std::string& s, const Rgb& rgb, int font, int line, bool bold) {
    auto a = vtkSmartPointer<vtkTextActor>::New();
    a->SetInput(s.c_str());
    vtkTextProperty* p = a->GetTextProperty();
    p->SetFontSize(font);
    p->SetFontFamilyToArial();
    p->SetBold(bold);
    p->SetColor(rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
    p->SetBackgroundColor(0.0, 0.0, 0.0);
    p->SetBackgroundOpacity(0.55);
    p->SetVerticalJustificationToTop();
    p->SetJustificationToLeft();
    // Anchored to the top-left corner of the window, one line every 1.35 font sizes.
    auto ref = vtkSmartPointer<vtkCoordinate>::New();
    ref->SetCoordinateSystemToNormalizedViewport();
    ref->SetValue(0.0, 1.0);
    vtkCoordinate* pos = a->GetPositionCoordinate();
    pos->SetCoordinateSystemToViewport();
    pos->SetReferenceCoordinate(ref);
    pos->SetValue(12.0, -10.0 - 1.35 * font * line);
    a->SetVisibility(o_.show_legend);
    return a;
  }

  void buildLegend() {
    for (auto& a : legend_actors_) ren_->RemoveActor2D(a);
    legend_actors_.clear();
    const int font = std::max(12, int(std::lround(18.0 * o_.height / 800.0)));
    const int m = int(o_.color_by);
    int line = 0;
    if (!s_.clouds.empty()) {  // a mesh or a trajectory alone: no point colouring to explain
      legend_actors_.push_back(text(s_.legend_titles[size_t(m)], Rgb{{255, 255, 255}}, font, line++, true));
      for (const LegendEntry& e : s_.legends[size_t(m)])
        legend_actors_.push_back(text("  " + e.text, e.rgb, font, line++, true));
    }
    if (!s_.meshes.empty() && o_.show_meshes) {
      size_t tris = 0;
      for (const auto& mm : s_.meshes) tris += mm.triangles.size();
      legend_actors_.push_back(text("  TIN: " + std::to_string(tris) + " triangles", s_.meshes.front().rgb, font,
                                    line++, true));
    }
    if (o_.show_trajectories)
      for (const TrajectoryLayer& t : s_.trajectories)
        legend_actors_.push_back(
            text("  " + t.name + ": " + std::to_string(t.path.size()) + " poses", t.rgb, font, line++, true));
    for (auto& a : legend_actors_) ren_->AddActor2D(a);
  }

  pcl::visualization::PCLVisualizer& v_;
  const ViewerScene& s_;
  ViewOptions o_;
  CameraPose initial_camera_;
  vtkRenderer* ren_ = nullptr;
  std::string help_;
  std::vector<pcl::PointCloud<pcl::PointXYZRGB>::Ptr> clouds_;
  std::vector<vtkSmartPointer<vtkActor>> mesh_actors_, traj_actors_;
  std::vector<vtkSmartPointer<vtkTextActor>> legend_actors_;
};

}  // namespace

void renderToPng(const ViewerScene& scene, const ViewOptions& opt, const std::string& png) {
  const DisplayGuard display(true);
  pcl::visualization::PCLVisualizer v(opt.title, false);
  vtkRenderWindow* win = v.getRenderWindow();
  win->SetOffScreenRendering(1);
  win->SetSize(opt.width, opt.height);
  win->SetMultiSamples(0);
  SceneView view(v, scene, opt);
  view.setHelp(opt.key_help);
  for (char k : opt.keys) view.key(std::string(1, k));
  win->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(win);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  int* dims = grab->GetOutput()->GetDimensions();
  if (dims[0] != opt.width || dims[1] != opt.height)
    throw std::runtime_error("the off-screen window is " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
                             ", not the requested " + std::to_string(opt.width) + "x" + std::to_string(opt.height));
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  writer->SetFileName(png.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0) throw std::runtime_error(png + ": cannot write the PNG");
}

void showInteractive(const ViewerScene& scene, const ViewOptions& opt) {
  const DisplayGuard display(false);
  int argc = 1;
  char name[] = "terramap";
  char* argv[] = {name, nullptr};
  vtkSmartPointer<TerramapStyle> style = vtkSmartPointer<TerramapStyle>::New();
  pcl::visualization::PCLVisualizer v(argc, argv, opt.title, style.Get(), true);
  v.setSize(opt.width, opt.height);
  SceneView view(v, scene, opt);
  view.setHelp(opt.key_help);
  for (char k : opt.keys) view.key(std::string(1, k));
  style->on_key = [&view](const std::string& k) { return view.key(k); };
  std::printf("terramap view: press h for the keys, q to quit\n");
  std::fflush(stdout);
  v.spin();
  style->on_key = nullptr;
}

}  // namespace terramap::viewer

extern "C" int terramap_viewer_abi() { return terramap::viewer::kViewerAbi; }

extern "C" int terramap_viewer_run(const terramap::viewer::ViewerScene* scene, const terramap::viewer::ViewOptions* opt,
                                   const char* png, char* err, size_t err_size) {
  try {
    if (!scene || !opt) throw std::runtime_error("no scene");
    if (png) terramap::viewer::renderToPng(*scene, *opt, png);
    else terramap::viewer::showInteractive(*scene, *opt);
    return 0;
  } catch (const std::exception& e) {
    if (err && err_size) std::snprintf(err, err_size, "%s", e.what());
  } catch (...) {
    if (err && err_size) std::snprintf(err, err_size, "unknown error in the viewer");
  }
  return 1;
}
