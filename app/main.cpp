// mdem: the command-line driver. `mdem run [SCENE] ...`, `mdem run --resume DIR`, `mdem prepare
// [SCENE] ...`, `mdem prepare --resume DIR`, `mdem check SCENE`, `mdem params`, `mdem analyse DIR`.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "analysis_run.hpp"
#include "biaxial_run.hpp"
#include "checkpoint.hpp"
#include "mdem/scene.hpp"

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
  std::string resume;
  auto* scene_opt = run->add_option("scene", scene_file, "Scene file (TOML); none: the built-in default scene");
  auto* out_opt = run->add_option("--out,-o", out, "Run folder to write")->capture_default_str();
  auto* set_opt = run->add_option("--set,-s", sets, "Override a scene value, KEY=VALUE (TOML value), repeatable");
  std::string preset;
  auto* preset_opt = run->add_option("--preset", preset,
                                     "paper (default) | fast: 1e5 compression cycles, errors within the "
                                     "seed-to-seed noise (docs/accuracy.md); --set still applies after it");
  run->add_option("--threads,-t", threads, "OpenMP threads (default: run.threads; 0 = up to all cores, fewer while that is faster)");
  auto* force_opt = run->add_flag("--force,-f", opt.force, "Replace an existing run folder");
  run->add_option("--resume,-r", resume,
                  "Continue the interrupted run (or preparation) in DIR from its checkpoint, with the scene in "
                  "DIR/scene.toml")
      ->excludes(scene_opt)
      ->excludes(out_opt)
      ->excludes(set_opt)
      ->excludes(force_opt)
      ->excludes(preset_opt)
      ->type_name("DIR");
  run->add_flag("--progress", progress, "Progress line on stderr even when it is not a terminal");
  run->add_flag("--quiet,-q", quiet, "No progress line");

  auto* prepare = app.add_subcommand(
      "prepare", "Prepare (or find in the cache) a scene's reference assembly, and stop: reference.state, "
                 "reference.json (solid fraction, coordination, fabric, stresses), summary.json");
  std::string prepare_file, prepare_out = "reference";
  std::vector<std::string> prepare_sets;
  bool prepare_force = false;
  int prepare_threads = -1;
  std::string prepare_resume;
  auto* prepare_scene = prepare->add_option("scene", prepare_file, "Scene file (TOML); none: the built-in default scene");
  auto* prepare_out_opt = prepare->add_option("--out,-o", prepare_out, "Folder to write")->capture_default_str();
  auto* prepare_set = prepare->add_option("--set,-s", prepare_sets, "Override a scene value, KEY=VALUE (TOML value), repeatable");
  prepare->add_option("--threads,-t", prepare_threads, "OpenMP threads (default: run.threads; 0 = up to all cores, fewer while that is faster)");
  auto* prepare_force_opt = prepare->add_flag("--force,-f", prepare_force, "Replace an existing folder");
  prepare->add_option("--resume,-r", prepare_resume,
                      "Continue the interrupted preparation in DIR from its checkpoint, with the scene in DIR/scene.toml")
      ->excludes(prepare_scene)
      ->excludes(prepare_out_opt)
      ->excludes(prepare_set)
      ->excludes(prepare_force_opt)
      ->type_name("DIR");
  prepare->add_flag("--quiet,-q", quiet, "No progress line");

  auto* check = app.add_subcommand("check", "Validate a scene without running it");
  std::string check_file;
  std::vector<std::string> check_sets;
  check->add_option("scene", check_file, "Scene file (TOML)")->required();
  check->add_option("--set,-s", check_sets, "Override a scene value, KEY=VALUE");

  auto* params = app.add_subcommand(
      "params", "Print every scene parameter (key, default, unit, range, what it is) as Markdown: docs/scene.md");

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
      // the file name its reference assembly is cached under: runs that share it share one
      // preparation (a workflow groups them by it)
      if (s.specimen.boundaries == "biaxial")
        std::cout << "# reference assembly: " << mdem::reference_cache_name(s, mdem::particle_file_hash(s))
                  << " (in run.cache, or .mdem-cache beside the run folder)\n";
      // the time steps against every critical one and the frame against the count (as a run's);
      // the steps are printed once they pass, so that a refused scene gets its one error line
      std::ostringstream steps;
      mdem::check_scene(s, steps, std::cerr);
      std::cerr << steps.str();
      std::cout << mdem::to_toml(s);
      std::cerr << check_file << ": valid scene\n";
      return 0;
    }
    if (*params) {
      std::cout << mdem::scene_parameters_markdown();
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
    if (*prepare) {
      scene_file = prepare_file;
      sets = prepare_sets;
      out = prepare_out;
      threads = prepare_threads;
      opt.force = prepare_force;
      opt.prepare_only = true;
      resume = prepare_resume;
    }
    if (!preset.empty()) {
      std::vector<std::string> p = mdem::preset_overrides(preset);
      sets.insert(sets.begin(), p.begin(), p.end());
    }
    if (threads >= 0) sets.push_back("run.threads=" + std::to_string(threads));
    if (!resume.empty()) {
      // the scene the run started with (the thread count may change: results do not depend on it)
      if (!std::filesystem::is_regular_file(resume + "/scene.toml"))
        throw mdem::InputError("--resume " + resume + ": no scene.toml there (not an mdem run folder)");
      scene_file = resume + "/scene.toml";
      out = resume;
      opt.resume = true;
    }
    const mdem::Scene s = mdem::load_scene(scene_file, sets);
    opt.out = out;
    opt.progress = quiet ? 0 : (progress ? 1 : -1);
    opt.scene_text = mdem::to_toml(s);
    mdem::install_interrupt_handlers();
    return mdem::run_scene(s, opt);
  } catch (const mdem::SceneError& e) {
    std::cerr << "mdem: error: " << e.what() << '\n';
    return 2;
  } catch (const mdem::InputError& e) {
    std::cerr << "mdem: error: " << e.what() << '\n';
    return 2;
  } catch (const mdem::Interrupted& e) {
    std::cerr << "mdem: " << e.what() << '\n';
    return 128 + e.signal();
  } catch (const std::exception& e) {
    std::cerr << "mdem: run failed: " << e.what() << '\n';
    return 1;
  }
}
