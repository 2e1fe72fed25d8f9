/// \file
/// `ejecta paraview OUT`: the standard views of a run's last snapshot, rendered by ParaView's
/// pvpython (under xvfb-run when there is no display).
#include "core/app/paraview_views.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace ejecta::app {

namespace {

/// pvpython script: argv[1] the output folder. Blocks are the parts (fields.xdmf names them);
/// particle blocks end in " particles". Writes view_structure.png (the deformed hexahedra by
/// plastic strain, eroded and converted ones hidden), view_particles.png (free particles by
/// speed, bonded ones grey), view_section.png (the hexahedra
/// by pressure and the particles by speed, seen across a symmetry plane of the model, or cut
/// through the middle of a full one) and views.pvsm (a state file for the GUI), and prints
/// each file written.
const char* kViews = R"py(import json, os, sys
from paraview.simple import *
from paraview import servermanager
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet
d = os.path.abspath(sys.argv[1])
summary = json.load(open(os.path.join(d, "summary.json")))
title = summary.get("title") or os.path.basename(d)
reader = XDMFReader(FileNames=[os.path.join(d, "fields.xdmf")])
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues) or [0.0]
t = times[-1]
reader.UpdatePipeline(t)
data = servermanager.Fetch(reader)
names = [data.GetMetaData(i).Get(vtkCompositeDataSet.NAME()) for i in range(data.GetNumberOfBlocks())]
present = [n for i, n in enumerate(names) if data.GetBlock(i) is not None]
hexes = [n for n in present if not n.endswith(" particles")]
particles = [n for n in present if n.endswith(" particles")]
# Selectors are paths in the reader's hierarchy, whose node names drop what XML names cannot
# hold ("soil particles" -> soilparticles); the block's own name is the node's label.
tree = reader.GetDataInformation().DataInformation.GetHierarchy()
path = {}
for node in tree.GetChildNodes(tree.GetRootNode(), False):
    path[tree.GetAttributeOrDefault(node, "label", tree.GetNodeName(node))] = tree.GetNodePath(node)
def blocks(which):
    return ExtractBlock(Input=reader, Selectors=[path[n] for n in which if n in path])
def alive(src):
    # Eroded and converted elements keep their cells (status 1, 2): hide them.
    if "status" not in [a.GetName() for a in src.CellData]:
        return src
    th = Threshold(Input=src, Scalars=["CELLS", "status"], LowerThreshold=0, UpperThreshold=0)
    th.ThresholdMethod = "Between"
    return th
def view(size=(1200, 900)):
    v = CreateView("RenderView")
    v.ViewSize = list(size)
    v.ViewTime = t
    v.OrientationAxesVisibility = 1
    v.Background = [1, 1, 1]
    v.UseColorPaletteForBackground = 0
    text = Text(Text="%s\nt = %.4g s" % (title, t))
    td = Show(text, v)
    td.FontSize = 14
    td.Color = [0, 0, 0]
    td.WindowLocation = "Upper Left Corner"
    return v
def colour(display, v, array, where, label):
    ColorBy(display, (where, array, "Magnitude") if array == "velocity" else (where, array))
    display.RescaleTransferFunctionToDataRange(True, False)
    display.SetScalarBarVisibility(v, True)
    bar = GetScalarBar(GetColorTransferFunction(array), v)
    bar.Title = label
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
def save(v, name):
    v.ResetCamera(False)
    Render(v)
    SaveScreenshot(os.path.join(d, name), v, ImageResolution=list(v.ViewSize))
    print(name)
if hexes:
    v = view()
    s = Show(alive(blocks(hexes)), v)
    s.SetRepresentationType("Surface With Edges")
    colour(s, v, "plastic_strain", "CELLS", "plastic strain")
    v.CameraPosition = [1, -1.6, 0.9]; v.CameraFocalPoint = [0, 0, 0]; v.CameraViewUp = [0, 0, 1]
    save(v, "view_structure.png")
def status_is(src, code, invert):
    th = Threshold(Input=src, Scalars=["POINTS", "status"], LowerThreshold=code,
                   UpperThreshold=code)
    th.ThresholdMethod = "Between"
    th.Invert = invert
    return th
if particles:
    v = view()
    src = blocks(particles)
    has_status = "status" in [a.GetName() for a in src.PointData]
    # Free particles by speed; bonded ones (status 1: riding their elements) small and grey.
    p = Show(status_is(src, 1, 1) if has_status else src, v)
    p.SetRepresentationType("Points")
    p.PointSize = 3
    colour(p, v, "velocity", "POINTS", "speed (m/s)")
    if has_status:
        b = Show(status_is(src, 1, 0), v)
        b.SetRepresentationType("Points")
        b.PointSize = 1
        b.ColorArrayName = ["POINTS", ""]
        b.AmbientColor = b.DiffuseColor = [0.6, 0.6, 0.6]
    if hexes:
        s = Show(alive(blocks(hexes)), v)
        s.SetRepresentationType("Wireframe")
        s.Opacity = 0.15
        s.ColorArrayName = ["POINTS", ""]
        s.AmbientColor = s.DiffuseColor = [0.3, 0.3, 0.3]
    v.CameraPosition = [1, -1.6, 0.9]; v.CameraFocalPoint = [0, 0, 0]; v.CameraViewUp = [0, 0, 1]
    save(v, "view_particles.png")
# The section: a symmetric model is seen across its plane (normal to y if it has one, else x);
# a full model is cut through the middle of its bounds, normal to y.
planes = summary.get("symmetry", {}).get("planes", [])
axes = [p["axis"] for p in planes]
axis = "y" if "y" in axes or not axes else axes[0]
k = "xyz".index(axis)
v = view()
if hexes:
    src = alive(blocks(hexes))
    if not planes:
        b = src.GetDataInformation().GetBounds()
        origin = [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])]
        normal = [0, 0, 0]; normal[k] = 1
        src = Clip(Input=src, ClipType="Plane", Crinkleclip=1)
        src.ClipType.Origin = origin
        src.ClipType.Normal = normal
    s = Show(src, v)
    colour(s, v, "pressure", "CELLS", "pressure (Pa)")
if particles:
    p = Show(blocks(particles), v)
    p.SetRepresentationType("Points")
    p.PointSize = 2
    colour(p, v, "velocity", "POINTS", "speed (m/s)")
look = [0, 0, 0]; look[k] = -1 if axis == "y" else 1
v.CameraPosition = look; v.CameraFocalPoint = [0, 0, 0]; v.CameraViewUp = [0, 0, 1]
save(v, "view_section.png")
SaveState(os.path.join(d, "views.pvsm"))
print("views.pvsm")
)py";

}  // namespace

int paraviewViews(const std::filesystem::path& dir, std::ostream& out, std::ostream& err) {
  if (!std::filesystem::exists(dir / "fields.xdmf")) {
    err << "ejecta: error: " << dir.string()
        << " holds no fields.xdmf (run with [output] field_interval to write field output)\n";
    return 2;
  }
  if (std::system("command -v pvpython > /dev/null 2>&1") != 0) {
    err << "ejecta: error: the views need ParaView's pvpython (apt-get install paraview "
           "python3-paraview xvfb); nothing written\n";
    return 1;
  }
  const auto script = dir / "paraview_views.py";
  std::ofstream(script) << kViews;
  // Without a display, a virtual one.
  const bool display = std::getenv("DISPLAY") != nullptr;
  if (!display && std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
    err << "ejecta: error: no display and no xvfb-run (apt-get install xvfb); nothing written\n";
    return 1;
  }
  const auto log = dir / "paraview_views.log";
  const std::string cmd = std::string(display ? "" : "xvfb-run -a ") + "pvpython '" +
                          script.string() + "' '" + dir.string() + "' > '" + log.string() +
                          "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  if (rc != 0) {
    err << "ejecta: error: pvpython failed (its output is in " << log.string() << "):\n"
        << text.str();
    return 1;
  }
  std::string made, line;
  for (std::istringstream lines(text.str()); std::getline(lines, line);)
    if (line.rfind("view", 0) == 0) made += (made.empty() ? "" : ", ") + line;
  out << "wrote the ParaView views into " << dir.string() << " (" << made << ")\n";
  return 0;
}

}  // namespace ejecta::app
