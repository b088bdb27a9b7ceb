// skelarm — the command-line interface: subcommands wire io → engine → JSON on stdout.
//
// Exit codes (exit_codes.hpp, DESIGN.md): 0 success; 1 finished but failed; 2 bad input or
// usage; 3 an output could not be written; 4 internal error; 130/143 SIGINT/SIGTERM. Every error
// is one line on stderr.

#if __has_include(<malloc.h>)
#include <malloc.h>  // mallopt (glibc)
#endif

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_values.hpp"
#include "commands.hpp"
#include "did_you_mean.hpp"
#include "engine/io/printable.hpp"
#include "engine/io/robot_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/model/ik.hpp"
#include "exit_codes.hpp"
#include "run_command.hpp"
#include "run_subcommands.hpp"

namespace skelarm::cli {
namespace {

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ')
    s.pop_back();
  return s;
}

void print_error(const std::string& message) {
  std::cerr << "skelarm: " << io::printable(one_line(message)) << '\n';  // input may hold ESC
}

/// Writes `j` to stdout; exit code 3 when that fails.
int print_json(const Json& j) {
  if (!all_finite(j))
    std::cerr << "skelarm: warning: some results are not finite and are printed as null\n";
  std::cout << j.dump(2) << '\n' << std::flush;
  if (!std::cout) {
    print_error("cannot write the result to standard output");
    return kExitOutput;
  }
  return kExitOk;
}

struct InspectArgs {
  std::string robot, q, dq, ddq, tau, gravity;
};

struct IkArgs {
  std::string robot, target, q0, method, max_iterations, tolerance, damping;
  bool no_retry{false};
};

int run_inspect(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                const Eigen::VectorXd& ddq, const Eigen::VectorXd& tau,
                const Eigen::Vector2d& gravity) {
  const Json j = inspect_json(arm, q, dq, ddq, tau, gravity);
  if (j["forward_dynamics_ddq"].is_null())
    std::cerr << "skelarm: warning: the mass matrix is singular at this q; "
                 "forward_dynamics_ddq and kinetic_energy_rate are null\n";
  return print_json(j);
}

int inspect_command(const InspectArgs& a, const CLI::App& sub) {
  const io::RobotFile robot = io::load_robot_file(a.robot);
  const ValueParser p(a.robot);
  const auto n = static_cast<std::size_t>(robot.arm.dof());
  const auto joints = [&](const char* option, const std::string& text) -> Eigen::VectorXd {
    if (sub.count(option) == 0) return Eigen::VectorXd::Zero(robot.arm.dof());
    return p.list(option, text, n, "one per joint");
  };
  const Eigen::VectorXd q = p.list("--q", a.q, n, "one per joint");
  const Eigen::VectorXd dq = joints("--dq", a.dq);
  const Eigen::VectorXd ddq = joints("--ddq", a.ddq);
  const Eigen::VectorXd tau = joints("--tau", a.tau);
  const Eigen::Vector2d gravity = sub.count("--gravity") == 0
                                      ? Eigen::Vector2d::Zero()
                                      : Eigen::Vector2d(p.list("--gravity", a.gravity, 2, "gx,gy"));
  return run_inspect(robot.arm, q, dq, ddq, tau, gravity);
}

int ik_command(const IkArgs& a, const CLI::App& sub) {
  const io::RobotFile robot = io::load_robot_file(a.robot);
  const ValueParser p(a.robot);
  const auto n = static_cast<std::size_t>(robot.arm.dof());
  const Eigen::Vector2d target(p.list("--target", a.target, 2, "x,y"));
  const Eigen::VectorXd q0 =
      sub.count("--q0") == 0 ? robot.q0() : p.list("--q0", a.q0, n, "one per joint");
  IkOptions options;
  if (sub.count("--method") != 0) {
    try {
      options.method = parse_ik_method(a.method);
    } catch (const std::invalid_argument& e) {
      p.fail("--method", e.what());
    }
  }
  if (sub.count("--max-iterations") != 0)
    options.max_iterations = p.integer_at_least("--max-iterations", a.max_iterations, 1);
  if (sub.count("--tolerance") != 0)
    options.position_tolerance = p.number_at_least("--tolerance", a.tolerance, 0.0);
  if (sub.count("--damping") != 0) options.damping = p.number_at_least("--damping", a.damping, 0.0);
  options.retry_at_limits = !a.no_retry;

  IkResult result;
  try {
    result = solve_ik(robot.arm, target, q0, options);
  } catch (const std::invalid_argument& e) {
    throw UsageError(a.robot + ": " + e.what());
  }
  const int code = print_json(ik_json(target, q0, options, result));
  return code != kExitOk ? code : (result.success ? kExitOk : kExitFailed);
}

void describe_program(CLI::App& app) {
  app.set_version_flag("--version", SKELARM_VERSION);
  app.require_subcommand(0, 1);
  app.footer(
      "Examples:\n"
      "  skelarm run scenarios/reach.toml --out out/reach\n"
      "  skelarm batch scenarios/reach.toml --controller "
      "scenarios/controllers/computed_torque.toml "
      "--controller scenarios/controllers/mpc.toml --out out/cmp\n"
      "  skelarm render out/reach/run.sklog.npz --fps 500 --video reach.mp4\n"
      "  skelarm report out/reach/run.sklog.npz --threshold 'endpoint.final_error<=0.001'\n"
      "  skelarm inspect scenarios/reach.toml --q=0.6,1.0 --dq=0.1,-0.2\n"
      "  skelarm ik scenarios/reach.toml --target=0.55,1.21 --method=lm\n" +
      std::string(exit_code_help()));
}

CLI::App* add_inspect(CLI::App& app, InspectArgs& ia) {
  CLI::App* inspect = app.add_subcommand(
      "inspect", "Kinematics and dynamics of the arm at one state, as one JSON object");
  inspect->add_option("ROBOT", ia.robot, "robot or scenario TOML file ([skeleton] section)")
      ->type_name("FILE")
      ->required();
  inspect->add_option("--q", ia.q, "joint angles (rad), comma-separated, one per joint")
      ->type_name("Q1,...,Qn")
      ->required();
  inspect->add_option("--dq", ia.dq, "joint velocities (rad/s), default 0")->type_name("V1,...,Vn");
  inspect->add_option("--ddq", ia.ddq, "joint accelerations (rad/s²), default 0")
      ->type_name("A1,...,An");
  inspect->add_option("--tau", ia.tau, "joint torques (N·m) for forward dynamics, default 0")
      ->type_name("T1,...,Tn");
  inspect
      ->add_option("--gravity", ia.gravity,
                   "gravity (m/s²) for bias and inverse/forward dynamics, default 0,0")
      ->type_name("GX,GY");
  inspect->footer(
      "Example:\n"
      "  skelarm inspect scenarios/reach.toml --q=0.6,1.0 --dq=0.1,-0.2 --tau=1,0 "
      "--gravity=0,-9.81\n"
      "Negative values: --q=-0.1,0.2 (or --q -0.1,0.2).");
  return inspect;
}

CLI::App* add_ik(CLI::App& app, IkArgs& ka) {
  CLI::App* ik = app.add_subcommand("ik", "One inverse-kinematics solve for the endpoint, as JSON");
  ik->add_option("ROBOT", ka.robot, "robot or scenario TOML file ([skeleton] section)")
      ->type_name("FILE")
      ->required();
  ik->add_option("--target", ka.target, "endpoint target (m)")->type_name("X,Y")->required();
  ik->add_option("--q0", ka.q0, "start joint angles (rad); default: the links' q0, else 0")
      ->type_name("Q1,...,Qn");
  ik->add_option("--method", ka.method,
                 "lm_sugihara (default), lm, sr_inverse, pseudoinverse or nr")
      ->type_name("METHOD");
  ik->add_option("--max-iterations", ka.max_iterations, "iteration limit (default 100)")
      ->type_name("N");
  ik->add_option("--tolerance", ka.tolerance, "endpoint position tolerance (m, default 1e-6)")
      ->type_name("M");
  ik->add_option("--damping", ka.damping, "damping added to the normal matrix (default 1e-3)")
      ->type_name("D");
  ik->add_flag(
      "--no-retry", ka.no_retry,
      "one attempt only, as the reference implementation (default: when the solve "
      "fails at a joint limit, retry from the wrapped, mirrored-elbow and mid-range seeds)");
  ik->footer(
      "Example:\n"
      "  skelarm ik scenarios/reach.toml --target=0.55,1.21 --q0=0.6,1.0 --method=lm_sugihara\n"
      "Exit code 1 when the solve did not succeed (the JSON is printed either way).");
  return ik;
}

/// The long option names `sub` takes, with their dashes.
std::vector<std::string> option_names(const CLI::App& sub) {
  std::vector<std::string> names;
  for (const CLI::Option* o : sub.get_options())
    for (const std::string& n : o->get_lnames())
      names.push_back("--" + n);
  return names;
}

/// The subcommands' names.
std::vector<std::string> command_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({}))
    names.push_back(sub->get_name());
  return names;
}

/// For an unexpected argument: " (did you mean …?)" naming the nearest option of the command
/// parsed, or the nearest command when none was; "" when nothing is near.
std::string suggestion(const CLI::App& app, const CLI::App* chosen, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.rfind("--", 0) == 0) {
      const std::string name = word.substr(0, word.find('='));
      const std::vector<std::string> known = option_names(chosen ? *chosen : app);
      if (std::find(known.begin(), known.end(), name) == known.end())
        return did_you_mean(name, known);
    } else if (!chosen && !word.empty() && word[0] != '-') {
      return did_you_mean(word, command_names(app));
    }
  }
  return {};
}

/// app.parse; a parse error becomes a UsageError pointing at the subcommand's help (with a
/// "did you mean" for a mistyped option or command). Returns the exit code of --help /
/// --version, or nullopt to go on.
std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    std::string help = "skelarm --help";
    const CLI::App* chosen = nullptr;
    for (const CLI::App* sub : app.get_subcommands())
      if (sub->parsed()) {
        help = "skelarm " + sub->get_name() + " --help";
        chosen = sub;
      }
    const std::string hint =
        dynamic_cast<const CLI::ExtrasError*>(&e) ? suggestion(app, chosen, argc, argv) : "";
    throw UsageError(one_line(e.what()) + hint + " (see '" + help + "')");
  }
  return std::nullopt;
}

/// `skelarm help [COMMAND]`: the program's help, or one command's (as COMMAND --help).
struct HelpArgs {
  std::string command;
};

CLI::App* add_help(CLI::App& app, HelpArgs& ha) {
  CLI::App* help = app.add_subcommand("help", "Show the help of skelarm, or of one command");
  help->add_option("COMMAND", ha.command, "the command whose help to show")->type_name("COMMAND");
  return help;
}

int help_command(const CLI::App& app, const HelpArgs& ha) {
  if (ha.command.empty()) {
    // app.help() would show the help of the command parsed (this one): format the program's.
    std::cout << app.get_formatter()->make_help(&app, app.get_name(), CLI::AppFormatMode::Normal);
    return kExitOk;
  }
  for (const CLI::App* sub : app.get_subcommands({}))
    if (sub->get_name() == ha.command) {
      std::cout << sub->help(app.get_name());
      return kExitOk;
    }
  throw UsageError("help: there is no command '" + ha.command + "'" +
                   did_you_mean(ha.command, command_names(app)) + " (see 'skelarm --help')");
}

int run(int argc, char** argv) {
  CLI::App app{
      "skelarm: planar N-link robot-arm simulator. Units are SI. Angles are in degrees in "
      "scenario files and for run's --pose; in radians for inspect's --q, --dq, --ddq and ik's "
      "--q0 (as in their JSON output).\nWith no arguments, runs the built-in default scenario "
      "(scenarios/reach.toml) into ./out/reach/. 'skelarm help COMMAND' shows a command's "
      "options.",
      "skelarm"};
  describe_program(app);
  // Registered in the order --help lists them.
  InspectArgs ia;
  CLI::App* inspect = add_inspect(app, ia);
  const std::function<int()> run_chosen = add_run_subcommands(app);
  IkArgs ka;
  CLI::App* ik = add_ik(app, ka);
  HelpArgs ha;
  CLI::App* help = add_help(app, ha);
  if (const std::optional<int> code = parse(app, argc, argv)) return *code;

  if (help->parsed()) return help_command(app, ha);

  if (inspect->parsed()) return inspect_command(ia, *inspect);
  if (ik->parsed()) return ik_command(ka, *ik);
  if (const int code = run_chosen(); code >= 0) return code;
  return run_default();
}

}  // namespace
}  // namespace skelarm::cli

int main(int argc, char** argv) {
  using namespace skelarm;
#if defined(M_ARENA_MAX)
  // glibc reserves 64 MB of address space per malloc arena, one arena per thread that allocates
  // up to 8 per core: the encoder pool and Mesa's threads then pass a CI job's `ulimit -v`
  // (512 MB) on a 100 MB rendering. Two arenas keep the reservation small (no measurable cost
  // to the render time); MALLOC_ARENA_MAX in the environment still decides when set.
  if (std::getenv("MALLOC_ARENA_MAX") == nullptr) mallopt(M_ARENA_MAX, 2);
#endif
  try {
    return cli::run(argc, argv);
  } catch (...) {
    const cli::ExitReport report = cli::exit_report(std::current_exception());
    cli::print_error(report.message);
    return report.code;
  }
}
