// mdem: the command-line driver. `mdem run [SCENE] ...`, `mdem check SCENE`, `mdem analyse DIR`.
#include <CLI/CLI.hpp>
#include <iostream>

#include "analysis_run.hpp"
#include "biaxial_run.hpp"
#include "scene.hpp"

int main(int argc, char** argv) {
  CLI::App app{"mdem: 2D discrete elements with rolling resistance (Iwashita & Oda's MDEM)"};
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "Run a scene (default: the paper's alpha = 5 biaxial test)");
  std::string scene_file;
  std::vector<std::string> sets;
  mdem::RunOptions opt;
  std::string out = "run";
  int threads = -1;
  bool progress = false, quiet = false;
  run->add_option("scene", scene_file, "Scene file (TOML); none: the built-in default scene");
  run->add_option("--out,-o", out, "Run folder to write")->capture_default_str();
  run->add_option("--set,-s", sets, "Override a scene value, KEY=VALUE (TOML value), repeatable");
  run->add_option("--threads,-t", threads, "OpenMP threads (default: run.threads, 0 = all cores)");
  run->add_flag("--force,-f", opt.force, "Replace an existing run folder");
  run->add_flag("--progress", progress, "Progress line on stderr even when it is not a terminal");
  run->add_flag("--quiet,-q", quiet, "No progress line");

  auto* check = app.add_subcommand("check", "Validate a scene without running it");
  std::string check_file;
  std::vector<std::string> check_sets;
  check->add_option("scene", check_file, "Scene file (TOML)")->required();
  check->add_option("--set,-s", check_sets, "Override a scene value, KEY=VALUE");

  auto* analyse = app.add_subcommand("analyse", "Analyse a run folder again (rotation, local strain, bands)");
  std::string analyse_dir;
  std::vector<std::string> analyse_sets;
  analyse->add_option("dir", analyse_dir, "Run folder (with stages/frame_NNNN.bin)")->required();
  analyse->add_option("--set,-s", analyse_sets, "Override an analysis value, e.g. analysis.band_width=5");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a bad command line is bad input: exit code 2
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*check) {
      const mdem::Scene s = mdem::load_scene(check_file, check_sets);
      std::cout << mdem::to_toml(s);
      std::cerr << check_file << ": valid scene\n";
      return 0;
    }
    if (*analyse) {
      // the run's own scene, with the overrides
      const std::filesystem::path dir = analyse_dir;
      if (!std::filesystem::is_directory(dir))
        throw mdem::InputError(analyse_dir + ": not a run folder");
      const mdem::Scene s = mdem::load_scene(dir / "scene.toml", analyse_sets);
      mdem::analyse_run(dir, s.analysis, [](const std::string& line) { std::cout << line << '\n'; });
      return 0;
    }
    if (threads >= 0) sets.push_back("run.threads=" + std::to_string(threads));
    const mdem::Scene s = mdem::load_scene(scene_file, sets);
    opt.out = out;
    opt.progress = quiet ? 0 : (progress ? 1 : -1);
    opt.scene_text = mdem::to_toml(s);
    return mdem::run_scene(s, opt);
  } catch (const mdem::SceneError& e) {
    std::cerr << "mdem: error: " << e.what() << '\n';
    return 2;
  } catch (const mdem::InputError& e) {
    std::cerr << "mdem: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mdem: run failed: " << e.what() << '\n';
    return 1;
  }
}
