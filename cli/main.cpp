// The tangle command line: parsing and dispatch only.
//   tangle check SCENE.toml [--set KEY=VALUE ...]
//   tangle run [SCENE.toml] [--out DIR] [--clean] [--from STATE] [--set KEY=VALUE ...]
//   tangle run --resume DIR
//   tangle sweep SCENE.toml --param NAME=v1,v2,... [--param ...] [--jobs N] [--out DIR] [--set ...]
//                [--clean | --resume]
//   tangle validate [--quick | --full] [--study NAME ...] [--out DIR] [--time-limit S]
//   tangle analyze RUN_DIR [--at STRAIN,STRAIN,...] [--out DIR]
//   tangle export-lammps [SCENE.toml] --out DIR [--from STATE] [--set KEY=VALUE ...]
//   tangle compare-lammps RUN_DIR LAMMPS_DIR [--out DIR]
//   tangle keys
// Exit codes: 0 ok, 1 run failure, 2 bad input (scene or command line), 3 stopped by a signal
// after writing a checkpoint.
#include <algorithm>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <unistd.h>

#include "cli/analyze.hpp"
#include "cli/lammps.hpp"
#include "cli/sweep.hpp"
#include "cli/versions.hpp"
#include "protocols/run.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/scene/default_scene.hpp"
#include "src/scene/schema.hpp"
#include "validation/validate.hpp"

namespace {

constexpr int kExitOk = 0, kExitRunFailed = 1, kExitBadInput = 2;

/// Writes a message to stderr, every line prefixed.
void report(const std::string& prefix, const std::string& message) {
  std::istringstream lines(message);
  std::string line;
  while (std::getline(lines, line)) std::cerr << prefix << line << "\n";
}

int check(const std::string& scene_file, const std::vector<std::string>& sets) {
  const tangle::SceneSpec scene = tangle::load_scene_file(scene_file, sets);
  const tangle::CheckedScene checked = tangle::check_job(scene);
  std::cout << scene.resolved_toml << "\n"
            << "# " << scene.source << ": scene '" << scene.name << "' is valid: " << checked.particles
            << " particles, " << checked.spheres << " spheres, " << checked.bonds << " bonds, " << checked.exclusions
            << " contact exclusions; terms: " << checked.terms << "\n";
  return kExitOk;
}

/// An option value that names a path must not be empty.
std::vector<std::string> command_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  return names;
}

/// "unknown command 'rnu' (did you mean 'run'?); commands: check, run, ...".
std::string unknown_command_text(const std::vector<std::string>& names, const std::string& word) {
  const std::string near = tangle::schema::closest(word, names);
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return "unknown command '" + tangle::shortened(word, tangle::kEchoedLength) + "'" +
         (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; commands: " + list;
}

const CLI::Validator kNotEmpty(
    [](std::string& value) { return value.empty() ? std::string("must not be empty") : std::string(); }, "PATH");

struct RunArguments {
  std::string scene_file, out_dir, from, resume;
  std::vector<std::string> sets;
  bool clean = false;
};

int run(const RunArguments& a) {
  if (!a.resume.empty()) {
    // The run's own scene, as it resolved it, and its latest checkpoint.
    const tangle::SceneSpec scene = tangle::load_scene_file(a.resume + "/scene.resolved.toml", {});
    return tangle::run_job(scene, a.resume, {tangle::OutputFolder::Resume, a.resume + "/checkpoint.state"});
  }
  const tangle::SceneSpec scene = a.scene_file.empty()
                                      ? tangle::load_scene_text(tangle::default_scene_text(), "<default>", a.sets)
                                      : tangle::load_scene_file(a.scene_file, a.sets);
  const tangle::RunStart start{a.clean ? tangle::OutputFolder::Clean : tangle::OutputFolder::Fresh, a.from};
  return tangle::run_job(scene, a.out_dir.empty() ? scene.output.directory : a.out_dir, start);
}

std::string own_executable(const char* argv0) {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string(argv0);
}

}  // namespace

int main(int argc, char** argv) {
  // Ceres (the Burr fit of `analyze`) writes through glog; a singular covariance, which the fit
  // reports as missing deviations, is not an error of the command.
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"tangle: discrete-element simulation of entangled staple-like particles"};
  std::string version = std::string("tangle ") + TANGLE_VERSION + "\n" + tangle::dependency_versions();
  while (!version.empty() && version.back() == '\n') version.pop_back();
  app.set_version_flag("--version", version, "Print the version of tangle and of the libraries it uses");
  app.require_subcommand(1);

  std::string scene_file;
  std::vector<std::string> sets;
  const std::string set_help = "Override a scene key, KEY=VALUE (VALUE is TOML; a bare word is a string); repeatable";

  CLI::App* check_cmd = app.add_subcommand("check", "Validate a scene, build it and print the resolved scene");
  check_cmd->add_option("scene", scene_file, "Scene file (TOML)")->required();
  check_cmd->add_option("--set", sets, set_help)->allow_extra_args(false);

  RunArguments run_args;
  CLI::App* run_cmd = app.add_subcommand("run", "Run a scene (the embedded default scene without a file)");
  CLI::Option* scene_option = run_cmd->add_option("scene", run_args.scene_file, "Scene file (TOML); omitted: the default scene");
  run_cmd->add_option("--out", run_args.out_dir, "Output directory (default: the scene's output.directory)")
      ->check(kNotEmpty);
  run_cmd->add_option("--set", run_args.sets, set_help)->allow_extra_args(false);
  run_cmd->add_flag("--clean", run_args.clean, "Remove a previous run's outputs from the output directory first");
  run_cmd->add_option("--from", run_args.from, "Start from a state file of another run (e.g. DIR/poured.state)");
  run_cmd->add_option("--resume", run_args.resume, "Resume the stopped run in DIR from its checkpoint")
      ->excludes(scene_option)
      ->excludes("--out")
      ->excludes("--set")
      ->excludes("--clean")
      ->excludes("--from");

  tangle::SweepRequest sweep;
  CLI::App* sweep_cmd = app.add_subcommand("sweep", "Run a scene over combinations of parameter values, in parallel");
  sweep_cmd->add_option("scene", sweep.scene_file, "Scene file (TOML)")->required();
  sweep_cmd->add_option("--param", sweep.params,
                        "NAME=v1,v2,...: a scene key, or theta / mu / rate for the pair test; repeatable")
      ->required()
      ->allow_extra_args(false);
  sweep_cmd->add_option("--jobs", sweep.jobs, "Combinations run at once")->capture_default_str();
  sweep_cmd->add_option("--out", sweep.out_dir, "Output directory")->capture_default_str()->check(kNotEmpty);
  sweep_cmd->add_option("--set", sweep.sets, set_help)->allow_extra_args(false);
  bool sweep_clean = false, sweep_resume = false;
  CLI::Option* sweep_clean_flag =
      sweep_cmd->add_flag("--clean", sweep_clean, "Run every case again in a folder that holds a sweep");
  sweep_cmd
      ->add_flag("--resume", sweep_resume,
                 "Continue the stopped sweep in the folder: ended cases kept, interrupted ones from their checkpoints")
      ->excludes(sweep_clean_flag);

  tangle::validation::ValidateRequest validate;
  bool full = false;
  std::string study_list;
  for (const std::string& n : tangle::validation::study_names()) study_list += (study_list.empty() ? "" : ", ") + n;
  CLI::App* validate_cmd =
      app.add_subcommand("validate", "Run the validation studies and write a Markdown report with tables and plots");
  CLI::Option* quick_flag = validate_cmd->add_flag("--quick", "The cheap cases of each study (the default; CI runs them)");
  validate_cmd->add_flag("--full", full, "The full studies (tens of minutes)")->excludes(quick_flag);
  validate_cmd->add_option("--study", validate.studies, "Run only this study (repeatable): " + study_list)
      ->allow_extra_args(false);
  validate_cmd->add_option("--out", validate.out_dir, "Output directory of the report")
      ->capture_default_str()
      ->check(kNotEmpty);
  validate_cmd->add_option("--time-limit", validate.time_limit,
                           "Wall-time limit of each run [s]; 0: 120 s quick, 900 s full")
      ->capture_default_str();
  validate_cmd->add_option("--jobs", validate.jobs, "Runs made at once (wall times stay fair up to the number of cores)")
      ->capture_default_str();

  tangle::AnalyzeRequest analyze;
  CLI::App* analyze_cmd = app.add_subcommand(
      "analyze", "Analyse the saved states of a run, or of each case of a sweep: entanglement, staple forces, chains");
  analyze_cmd->add_option("run_dir", analyze.run_dir, "Output folder of a run (or of a sweep)")->required();
  analyze_cmd->add_option("--at", analyze.strains,
                          "Strains whose nearest states are analysed, e.g. 0,0.5,1 (default: every state of a run; "
                          "strain 0 of each case of a sweep)")
      ->delimiter(',')
      ->allow_extra_args(false);
  analyze_cmd->add_option("--out", analyze.out_dir, "Output folder (default: RUN_DIR/analysis)");

  tangle::ExportLammpsRequest export_request;
  CLI::App* export_cmd = app.add_subcommand(
      "export-lammps", "Write the scene as a LAMMPS deck (BPM + GRANULAR) that runs tangle's explicit path");
  export_cmd->add_option("scene", export_request.scene_file, "Scene file (TOML); omitted: the default scene");
  export_cmd->add_option("--set", export_request.sets, set_help)->allow_extra_args(false);
  export_cmd->add_option("--out", export_request.out_dir, "Output folder of the deck")->required()->check(kNotEmpty);
  export_cmd->add_option("--from", export_request.pile_state,
                         "A bundle scene: the clawed pile the deck pulls (DIR/clawed.state of a tangle run)");

  tangle::CompareLammpsRequest compare_request;
  CLI::App* compare_cmd = app.add_subcommand(
      "compare-lammps", "Put a LAMMPS run of an exported deck beside the tangle run of the same scene");
  compare_cmd->add_option("run_dir", compare_request.run_dir, "Output folder of the tangle run")->required();
  compare_cmd->add_option("lammps_dir", compare_request.lammps_dir, "Folder the deck ran in")->required();
  compare_cmd->add_option("--out", compare_request.out_dir, "Output folder (default: LAMMPS_DIR)")->check(kNotEmpty);

  app.add_subcommand("keys", "Print the reference of every scene key (Markdown)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    const std::vector<std::string> commands = command_names(app);
    const bool unknown_command =
        argc > 1 && argv[1][0] != '-' && std::find(commands.begin(), commands.end(), argv[1]) == commands.end();
    report("tangle: error: ", unknown_command ? unknown_command_text(commands, argv[1]) : std::string(e.what()));
    std::cerr << "Run with --help for usage.\n";
    return kExitBadInput;
  }

  try {
    if (*check_cmd) return check(scene_file, sets);
    if (*run_cmd) return run(run_args);
    if (*validate_cmd) {
      validate.quick = !full;
      validate.executable = own_executable(argv[0]);
      return tangle::validation::run_validation(validate);
    }
    if (*analyze_cmd) return tangle::run_analysis(analyze);
    if (*export_cmd) return tangle::run_export_lammps(export_request);
    if (*compare_cmd) return tangle::run_compare_lammps(compare_request);
    if (*sweep_cmd) {
      sweep.executable = own_executable(argv[0]);
      sweep.folder = sweep_resume  ? tangle::OutputFolder::Resume
                     : sweep_clean ? tangle::OutputFolder::Clean
                                   : tangle::OutputFolder::Fresh;
      return tangle::run_sweep(sweep);
    }
    std::cout << tangle::scene_schema().key_reference_markdown();
    return kExitOk;
  } catch (const tangle::InputError& e) {
    report("tangle: error: ", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    report("tangle: run failed: ", e.what());
    return kExitRunFailed;
  }
}
