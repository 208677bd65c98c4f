#include "output.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

namespace fs = std::filesystem;

namespace mdem {

OutputFolder::OutputFolder(fs::path dir, bool force) : dir_(std::move(dir)) {
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    if (!fs::is_directory(dir_, ec)) throw std::runtime_error("output " + dir_.string() + " exists and is not a folder");
    if (!fs::is_empty(dir_, ec)) {
      if (!force)
        throw std::runtime_error("output folder " + dir_.string() +
                                 " exists and is not empty; choose another --out or add --force");
      for (const auto& e : fs::directory_iterator(dir_)) fs::remove_all(e.path(), ec);
    }
  }
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) throw std::runtime_error("cannot create output folder " + dir_.string() + ": " + ec.message());
}

void OutputFolder::write_text(const std::string& name, const std::string& text) const {
  const fs::path target = path(name);
  const fs::path tmp = target.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream o(tmp, std::ios::trunc);
    o << text;
    o.flush();
    if (!o) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + target.string() + ": " + std::strerror(errno));
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) throw std::runtime_error("cannot write " + target.string() + ": " + ec.message());
}

const std::vector<std::string>& History::columns() {
  static const std::vector<std::string> c = {
      "cycle", "time", "eps11", "epsv", "sigma11", "sigma22", "sigma12", "sigma21", "stress_ratio",
      "platen_stress", "couple1", "couple2", "coordination", "sliding_fraction", "rolling_slip_fraction",
      "kinetic_energy", "unbalanced_ratio", "membrane_load_share", "area", "height"};
  return c;
}

History::History(const fs::path& file) : file_(file) {
  f_.reset(std::fopen(file.c_str(), "w"));
  if (!f_) throw std::runtime_error("cannot write " + file.string() + ": " + std::strerror(errno));
  std::fputs(
      "# mdem history of the compression phase, one row per recording interval. SI units.\n"
      "# Axes: paper's x1 = vertical (y in files), x2 = lateral (x). Compression positive.\n"
      "# cycle [-] since the start of compression; time [s]; eps11 [-] platen displacement / initial height;\n"
      "# epsv [-] (A0 - A)/A0, A the area inside platens and membranes (dilation negative);\n"
      "# sigma11, sigma22 [Pa] contact-based stress of the inner discs (paper's sigma11 = vertical);\n"
      "# sigma12 [Pa] = sigma(plane normal x1, force x2), sigma21 likewise; stress_ratio = sigma11/sigma22;\n"
      "# platen_stress [Pa] mean platen load / mean width; couple1, couple2 [N/m] couple stress m_13, m_23;\n"
      "# coordination [-] contacts per inner disc (walls, membranes included); sliding_fraction,\n"
      "# rolling_slip_fraction [-] of touching disc-disc contacts; kinetic_energy [J/m] inner discs;\n"
      "# unbalanced_ratio [-] mean |net force| / mean |contact force|; membrane_load_share [-] axial load\n"
      "# carried by the membrane ends / platen load; area [m^2]; height [m].\n",
      f_.get());
  for (std::size_t k = 0; k < columns().size(); ++k)
    std::fprintf(f_.get(), "%s%s", k ? "," : "", columns()[k].c_str());
  std::fputc('\n', f_.get());
  std::fflush(f_.get());
}

void History::row(std::initializer_list<double> values) {
  std::size_t k = 0;
  for (double v : values) std::fprintf(f_.get(), "%s%.10g", k++ ? "," : "", v);
  std::fputc('\n', f_.get());
  if (std::fflush(f_.get()) != 0 || std::ferror(f_.get()))
    throw std::runtime_error("cannot write " + file_.string() + ": " + std::strerror(errno));
}

struct Snapshots::Impl {};
Snapshots::Snapshots(const OutputFolder&, bool) : impl_(std::make_unique<Impl>()) {}
Snapshots::~Snapshots() = default;
void Snapshots::write(const System&, const BiaxialMeasures&, double, double, double, double, double) {}

}  // namespace mdem
