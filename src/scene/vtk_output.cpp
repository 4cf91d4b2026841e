#include "scene/vtk_output.hpp"

#include <iomanip>
#include <sstream>

#include "core/output_dir.hpp"

namespace breaksim::scene {

Vec3 lane_offset(int lane, double spacing) { return Vec3((lane % 8) * spacing, (lane / 8) * spacing, 0); }

void write_vtk_series(const std::filesystem::path& dir, const std::vector<std::vector<sim::LaneSnapshot>>& snaps,
                      double spacing) {
  size_t nt = 0;
  for (const auto& lane : snaps) nt = std::max(nt, lane.size());
  std::ostringstream series;
  series << "{\n  \"file-series-version\": \"1.0\",\n  \"files\": [\n";
  for (size_t k = 0; k < nt; ++k) {
    std::vector<Vec3> pts;
    std::vector<std::vector<int>> polys;
    std::vector<int> cell_id, cell_parent, cell_gen, cell_lane;
    std::vector<double> cell_size, cell_energy;
    double time = 0;
    for (size_t l = 0; l < snaps.size(); ++l) {
      if (k >= snaps[l].size()) continue;  // this lane ended earlier
      time = snaps[l][k].time;
      const Vec3 off = lane_offset(static_cast<int>(l), spacing);
      for (const sim::BodyView& b : snaps[l][k].bodies) {
        const int base = static_cast<int>(pts.size());
        for (const Vec3& v : b.local_shape.vertices) pts.push_back(b.rotation * v + b.position + off);
        for (const auto& f : b.local_shape.faces) {
          std::vector<int> poly;
          for (int i : f) poly.push_back(base + i);
          polys.push_back(std::move(poly));
          cell_id.push_back(b.id);
          cell_parent.push_back(b.parent);
          cell_gen.push_back(b.generation);
          cell_lane.push_back(static_cast<int>(l));
          cell_size.push_back(b.size);
          cell_energy.push_back(b.absorbed_specific_energy);
        }
      }
    }
    std::ostringstream o;
    o << std::setprecision(9);
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n"
      << "<Piece NumberOfPoints=\"" << pts.size() << "\" NumberOfPolys=\"" << polys.size() << "\">\n";
    o << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const Vec3& p : pts) o << p.x() << " " << p.y() << " " << p.z() << "\n";
    o << "</DataArray></Points>\n<Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (const auto& p : polys) {
      for (int i : p) o << i << " ";
      o << "\n";
    }
    o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    size_t off = 0;
    for (const auto& p : polys) o << (off += p.size()) << "\n";
    o << "</DataArray></Polys>\n<CellData Scalars=\"generation\">\n";
    auto int_array = [&](const char* name, const std::vector<int>& v) {
      o << "<DataArray type=\"Int32\" Name=\"" << name << "\" format=\"ascii\">\n";
      for (int x : v) o << x << "\n";
      o << "</DataArray>\n";
    };
    auto dbl_array = [&](const char* name, const std::vector<double>& v) {
      o << "<DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
      for (double x : v) o << x << "\n";
      o << "</DataArray>\n";
    };
    int_array("id", cell_id);
    int_array("parent", cell_parent);
    int_array("generation", cell_gen);
    int_array("lane", cell_lane);
    dbl_array("size_m", cell_size);
    dbl_array("absorbed_energy_J_per_kg", cell_energy);
    o << "</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
    std::ostringstream name;
    name << "bodies_" << std::setw(6) << std::setfill('0') << k << ".vtp";
    write_file_atomic(dir / name.str(), o.str());
    series << "    { \"name\": \"" << name.str() << "\", \"time\": " << std::setprecision(12) << time << " }"
           << (k + 1 < nt ? "," : "") << "\n";
  }
  series << "  ]\n}\n";
  write_file_atomic(dir / "bodies.vtp.series", series.str());
}

}  // namespace breaksim::scene
