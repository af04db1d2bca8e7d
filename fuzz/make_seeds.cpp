// Writes the fuzz targets' seed inputs into DIR/<target>/: the library's own parameters
// file, the mechanism presets' files and CSV tables, a free-vibration record and two short drive sweeps of the
// paper's stand (identification/experiments.hpp), in the targets' input formats.
// Usage: make_seeds DIR

#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cablestiff/identification/experiments.hpp"
#include "cablestiff/io/csv.hpp"
#include "cablestiff/io/frf_csv.hpp"
#include "cablestiff/io/json.hpp"
#include "cablestiff/io/mechanism_json.hpp"
#include "cablestiff/mechanism/presets.hpp"

namespace {

void write(const std::filesystem::path& file, const std::string& bytes) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream f(file, std::ios::binary);
  f << bytes;
  if (!f) throw std::runtime_error("make_seeds: cannot write " + file.string());
}

std::string bytesOf(const std::vector<double>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cablestiff;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  const Parameters<double> paper;

  std::ostringstream json;
  writeParametersJson(json, paper);
  write(dir / "fuzz_parameters_json" / "flat.json", json.str());
  std::ostringstream nested;
  nested << "{\"parameters\": ";
  writeParametersJson(nested, paper, "  ");
  nested << ",\n \"source\": {\"records\": [\"a.csv\", \"b.csv\"], \"seed\": 7}}\n";
  write(dir / "fuzz_parameters_json" / "nested.json", nested.str());
  write(dir / "fuzz_parameters_json" / "some.json",
        "{\"kL\": 1.6432e4, \"cable_law\": \"tension_only\"}");
  // 50,000 nested arrays (100 kB): far deeper than a recursive parser survives under
  // ASan (about 8,000 levels), so that the mutations start from such a file.
  const std::size_t depth = 50000;
  write(dir / "fuzz_parameters_json" / "deep.json",
        "{\"m\": " + std::string(depth, '[') + std::string(depth, ']') + "}");

  Mechanism<double> quill = quill4();
  quill.drives[0].current_limit = 10;
  quill.drives[1].coulomb = 0.01;
  quill.cables[2].law = CableLaw::tensionOnly;
  const Mechanism<double> presets[] = {paperStand(), paperStandModal(3), quill};
  const char* names[] = {"stand.json", "cantilever3.json", "quill4.json"};
  for (int k = 0; k < 3; ++k) {
    std::ostringstream os;
    writeMechanismJson(os, presets[k]);
    write(dir / "fuzz_mechanism_json" / names[k], os.str());
  }
  write(dir / "fuzz_mechanism_json" / "deep.json",
        "{\"mechanism\": {\"tip\": " + std::string(depth, '[') + std::string(depth, ']') + "}}");

  Series t;
  t.add("t [s]", {0, 1e-3, 2e-3})
      .add("x_n [m]", {1e-310, -0.0, 4.155e-5})
      .add("\"F1, F2\" [N]", {30, -2.5e-7, 1e300});
  std::ostringstream csv;
  writeCsv(t, csv);
  write(dir / "fuzz_csv" / "table.csv", csv.str());
  FrequencyResponse g;  // a compliance with a resonance at 10 Hz, as frf_csv.hpp reads it
  for (double f : {1.0, 9.5, 10.0, 10.5, 40.0}) {
    g.f.push_back(f);
    g.H.push_back(1e-4 / std::complex<double>(1 - f * f / 100, 0.01 * f / 10));
  }
  std::ostringstream frf;
  writeCsv(frequencyResponseSeries(g), frf);
  write(dir / "fuzz_csv" / "compliance.csv", frf.str());

  // A 2 s release sampled every 5 ms (21 periods), then dt first (fuzz_beam_identification).
  const FreeVibrationRecord release = beamRelease(paper, 1e-3, 2.0, 5e-3, 1e-6);
  std::vector<double> beam = {5e-3};
  beam.insert(beam.end(), release.x_n.begin(), release.x_n.end());
  write(dir / "fuzz_beam_identification" / "release.bin", bytesOf(beam));

  // Two 1.2 s sweeps sampled every 8 ms (151 rows, 125 after the trim of 0.1 s at each end),
  // block 0.1 s, cut-off 10 Hz: short, so that a run takes about a millisecond.
  CurrentSweep s;
  s.duration = 1.2, s.f0 = 2, s.f1 = 20;
  const DriveSweepRecord r1 = currentSweep(paper, s, {}, 8e-3);
  s.drive = 2;
  const DriveSweepRecord r2 = currentSweep(paper, s, {}, 8e-3);
  std::vector<double> drive = {0.1, 0.1, 10.0};
  for (std::size_t i = 0; i < r1.t.size(); ++i)
    for (const DriveSweepRecord* r : {&r1, &r2})
      for (const std::vector<double>* c :
           {&r->t, &r->x, &r->x_n, &r->phi1, &r->phi2, &r->i1, &r->i2})
        drive.push_back((*c)[i]);
  write(dir / "fuzz_drive_identification" / "sweeps.bin", bytesOf(drive));
  return 0;
}
