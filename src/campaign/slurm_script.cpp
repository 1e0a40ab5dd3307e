#include "campaign/slurm_script.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "campaign/estimate.hpp"
#include "config/cli_numbers.hpp"
#include "core/error.hpp"
#include "fmt/format.h"

namespace fs = std::filesystem;

namespace dragdem::campaign {
namespace {

constexpr std::size_t kMaxArrayTasks = 1000;

// Limits a task may get, in minutes: few distinct values, so few arrays.
constexpr int kLadder[] = {10, 30, 60, 120, 240, 480, 720, 1440, 2880, 4320, 7200, 10080};

// The first step of the ladder at or above `seconds` (its last one beyond it).
int ladder_up(double seconds) {
  for (int m : kLadder)
    if (m * 60 >= seconds) return m * 60;
  return kLadder[std::size(kLadder) - 1] * 60;
}

int cpus_of(const Campaign& cp, const SlurmOptions& opt) {
  return opt.cpus_per_task > 0 ? opt.cpus_per_task : std::max(1, cp.threads_per_case);
}

int max_limit(const SlurmOptions& opt) {
  return opt.time.empty() ? 24 * 3600 : parse_slurm_time(opt.time, "--time");
}

int warn_seconds(int limit, const SlurmOptions& opt) {
  if (opt.signal_before > 0) return std::min(opt.signal_before, std::max(1, limit - 1));
  return std::min(600, limit / 2);
}

// "--qos=long --mem 4G" -> one "#SBATCH" line per option (with its value words).
std::vector<std::string> extra_lines(const std::string& extra) {
  std::vector<std::string> lines;
  std::istringstream in(extra);
  std::string w;
  while (in >> w) {
    if (w.rfind("-", 0) == 0 || lines.empty()) lines.push_back(w);
    else lines.back() += " " + w;
  }
  return lines;
}

// What the tasks of an array do, for the script's first comment and its ITEMS.
struct KindText {
  const char* tasks;
  const char* items;
};
KindText kind_text(ArrayJob::Kind k) {
  switch (k) {
    case ArrayJob::Kind::SharedBeds: return {"shared beds to pour", "the shared beds' configurations"};
    case ArrayJob::Kind::Beds: return {"beds to prepare", "the beds' configurations"};
    case ArrayJob::Kind::Cases: return {"cases", "the case directories"};
  }
  return {"?", "?"};
}

std::string header(const Campaign& cp, const SlurmOptions& opt, const ArrayJob& job, int cpus, const std::string& tag) {
  const KindText what = kind_text(job.kind);
  std::string h = "#!/bin/bash\n";
  h += fmt::format("# dragdem campaign {} ({}): {} {}, written by `dragdem sweep --slurm`.\n", cp.name,
                   cp.file.string(), job.items.size(), what.tasks);
  h += fmt::format("#SBATCH --job-name=dragdem-{}-{}\n", cp.name, tag);
  h += fmt::format("#SBATCH --array=0-{}\n", job.items.size() - 1);
  h += fmt::format("#SBATCH --time={}\n", format_slurm_time(job.time_limit));
  h += "#SBATCH --ntasks=1\n";
  h += fmt::format("#SBATCH --cpus-per-task={}\n", cpus);
  h += fmt::format("#SBATCH --output={}\n", (cp.output / "slurm" / "logs" / fmt::format("{}-%A_%a.out", tag)).string());
  h += "#SBATCH --open-mode=append\n";
  if (!opt.partition.empty()) h += fmt::format("#SBATCH --partition={}\n", opt.partition);
  if (!opt.account.empty()) h += fmt::format("#SBATCH --account={}\n", opt.account);
  if (job.kind == ArrayJob::Kind::Cases) {
    h += fmt::format("#SBATCH --signal=B:USR1@{}\n", job.warn);
    h += "#SBATCH --requeue\n";
  }
  for (const auto& l : extra_lines(opt.extra)) h += fmt::format("#SBATCH {}\n", l);
  h += "set -u\n";
  h += fmt::format("DRAGDEM={}\n", shell_quote(opt.program.string()));
  h += fmt::format("CAMPAIGN={}\n", shell_quote(fs::absolute(cp.file).lexically_normal().string()));
  h += fmt::format("ITEMS=(  # {}, one per task\n", what.items);
  for (const auto& it : job.items) h += "  " + shell_quote(it) + "\n";
  h += ")\nITEM=${ITEMS[$SLURM_ARRAY_TASK_ID]}\n";
  return h;
}

// `flags`: "--shared " for a shared bed's task (it pours only the shared
// bed); "--no-shared-pour " for a carving after the shared beds' array (it
// fails rather than pour a shared bed that array could not, while the other
// carvings of it wait on its lock, each holding a node); "" otherwise.
std::string bed_body(const std::string& flags) {
  return fmt::format("exec \"$DRAGDEM\" prepare {}\"$ITEM\" -j \"${{SLURM_CPUS_PER_TASK:-1}}\" --set {}\n", flags,
                     kPourProgress);
}

// The task runs the case in the background so that the shell can take
// Slurm's warning (USR1, sent to the shell alone): it passes it on, the run
// writes its checkpoint and `--run-case` exits 3, and the task requeues
// itself. A TERM (scancel, the limit itself) reaches every process of the
// job, the run included: the shell only waits for the case to stop, and
// does not requeue it.
std::string case_body(const SlurmOptions& opt) {
  return fmt::format(
      "warned=0\nchild=\n"
      "trap 'warned=1; [ -n \"$child\" ] && kill -USR1 \"$child\" 2>/dev/null' USR1\n"
      "trap ':' TERM INT\n"
      "\"$DRAGDEM\" sweep \"$CAMPAIGN\" --run-case \"$ITEM\" -j \"${{SLURM_CPUS_PER_TASK:-1}}\" &\n"
      "child=$!\n"
      "while :; do wait \"$child\"; rc=$?; kill -0 \"$child\" 2>/dev/null || break; done\n"
      "if [ \"$rc\" -eq 3 ] && [ \"$warned\" -eq 1 ]; then\n"
      "  if [ \"${{SLURM_RESTART_COUNT:-0}}\" -lt {0} ]; then\n"
      "    echo \"dragdem: $ITEM checkpointed before the time limit; requeueing job $SLURM_JOB_ID\"\n"
      "    scontrol requeue \"$SLURM_JOB_ID\" && exit 0\n"
      "    echo \"dragdem: scontrol requeue failed; submit the campaign again to continue $ITEM\"\n"
      "  else\n"
      "    echo \"dragdem: $ITEM was requeued {0} times; not again (submit the campaign again to continue it)\"\n"
      "  fi\n"
      "fi\n"
      "exit \"$rc\"\n",
      opt.max_requeues);
}

}  // namespace

namespace {

bool is_control(char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }

// The characters that would end a line, a word or a quoted string of the script.
std::optional<char> unsafe_char(const std::string& value, bool spaces_allowed) {
  for (char c : value)
    if (is_control(c) || (!spaces_allowed && c == ' ') || c == '\'' || c == '"' || c == '`' || c == '\\')
      return c;
  return std::nullopt;
}

std::string shown(char c) {
  return is_control(c) ? fmt::format("the control character 0x{:02x}", static_cast<unsigned char>(c))
                       : c == ' ' ? std::string("a space") : fmt::format("the quote {}", c);
}

}  // namespace

void check_script_word(const std::string& value, const std::string& what) {
  if (const auto c = unsafe_char(value, false))
    throw Error(fmt::format("{} {:?}: contains {}, which a Slurm script cannot hold safely (an #SBATCH line would end "
                            "or split there); nothing was written or submitted",
                            what, value, shown(*c)));
}

void check_script_values(const Campaign& cp, const SlurmOptions& opt) {
  check_script_word(opt.partition, "--partition");
  check_script_word(opt.account, "--account");
  if (const auto c = unsafe_char(opt.extra, true))
    throw Error(fmt::format("--extra {:?}: contains {}, which a Slurm script cannot hold safely; give sbatch options "
                            "separated by spaces, without quotes; nothing was written or submitted",
                            opt.extra, shown(*c)));
  check_script_word(cp.name, fmt::format("{}: campaign.name", cp.file.string()));
  check_script_word((cp.output / "slurm" / "logs").string(), fmt::format("{}: the output directory", cp.file.string()));
  // The rest is single-quoted in the script; a control character would still end its comment line.
  for (const auto& [value, what] : {std::pair{opt.program.string(), std::string("the dragdem program")},
                                    std::pair{fs::absolute(cp.file).string(), std::string("the campaign file")}})
    for (char c : value)
      if (is_control(c))
        throw Error(fmt::format("{} {:?}: contains {}, which a Slurm script cannot hold safely", what, value, shown(c)));
  for (const auto& c : cp.cases)
    for (char ch : c.dir + c.bed_file)
      if (is_control(ch))
        throw Error(fmt::format("{}: case {:?}: its directory or bed contains {}, which a Slurm script cannot hold "
                                "safely", cp.file.string(), c.dir, shown(ch)));
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int parse_slurm_time(const std::string& text, const std::string& what) {
  return static_cast<int>(config::parse_duration_option(text, what));  // at most a year: fits an int
}

std::string format_slurm_time(int seconds) {
  const int d = seconds / 86400, h = seconds / 3600 % 24, m = seconds / 60 % 60, s = seconds % 60;
  if (d > 0) return fmt::format("{}-{:02}:{:02}:{:02}", d, h, m, s);
  return fmt::format("{:02}:{:02}:{:02}", h, m, s);
}

double case_seconds(const Case& c, double ns_per_grain_step, int cpus) {
  return c.cost * ns_per_grain_step * 1e-9 / std::max(1, cpus);
}

int case_time_limit(const Case& c, const SlurmOptions& opt, int cpus) {
  const double want = case_seconds(c, opt.ns_per_grain_step, cpus) * opt.margin + kStartupSeconds;
  return std::min(ladder_up(want), max_limit(opt));
}

fs::path bed_config_file(const std::string& bed_file) { return fs::path(bed_file).replace_extension(".toml"); }

bool needs_shared_pour(const Case& c) {
  return !c.bed_file.empty() && !fs::exists(c.bed_file) && !c.base_bed_file.empty() && !fs::exists(c.base_bed_file);
}

namespace {

// A bed task's limit: generous, for the settling time of the estimate is a
// fit that misses single beds by up to 2.2 times (docs/campaigns.md), and a
// pour stopped at its limit is continued only when the campaign is submitted again.
int bed_time_limit(double seconds, const SlurmOptions& opt) {
  return std::min(max_limit(opt), ladder_up(std::max(3600.0, 4 * seconds * opt.margin + kStartupSeconds)));
}

double task_seconds(double grain_steps, const SlurmOptions& opt, int cpus) {
  return grain_steps * opt.ns_per_grain_step * 1e-9 / cpus;
}

EstimateOptions estimate_options(const SlurmOptions& opt) {
  EstimateOptions eo;
  eo.ns_per_grain_step = opt.ns_per_grain_step;
  return eo;
}

// The shared beds to pour: each once, its limit from the longest pour among them.
std::optional<ArrayJob> plan_shared_beds(const Campaign& cp, const std::vector<std::size_t>& cases,
                                         const SlurmOptions& opt, int cpus) {
  ArrayJob j;
  j.kind = ArrayJob::Kind::SharedBeds;
  std::set<std::string> seen;
  double longest = 0;
  for (std::size_t i : cases) {
    const auto& c = cp.cases[i];
    if (!needs_shared_pour(c) || !seen.insert(c.base_bed_file).second) continue;
    j.items.push_back(bed_config_file(c.base_bed_file).string());
    longest = std::max(longest, task_seconds(bed_grain_steps(c, estimate_options(opt)), opt, cpus));
  }
  if (j.items.empty()) return std::nullopt;
  j.time_limit = bed_time_limit(longest, opt);
  return j;
}

// The beds to prepare: each missing one once, its limit from the longest
// among them. A carving whose shared bed is cached, or poured by the shared
// beds' array before it (`after_shared`), only settles its carved bed, so
// costs a carving, not a pour (about 2 h against 24 h at the paper's scale).
std::optional<ArrayJob> plan_beds(const Campaign& cp, const std::vector<std::size_t>& cases, const SlurmOptions& opt,
                                  int cpus, bool after_shared) {
  ArrayJob j;
  j.kind = ArrayJob::Kind::Beds;
  std::set<std::string> seen;
  double longest = 0;
  const auto eo = estimate_options(opt);
  for (std::size_t i : cases) {
    const auto& c = cp.cases[i];
    if (c.bed_file.empty() || fs::exists(c.bed_file)) continue;
    const fs::path toml = bed_config_file(c.bed_file);
    if (!seen.insert(toml.string()).second) continue;
    j.items.push_back(toml.string());
    const bool carving = !c.base_bed_file.empty() && (after_shared || fs::exists(c.base_bed_file));
    longest = std::max(longest, task_seconds(carving ? carve_grain_steps(c, eo) : bed_grain_steps(c, eo), opt, cpus));
  }
  if (j.items.empty()) return std::nullopt;
  j.time_limit = bed_time_limit(longest, opt);
  return j;
}

}  // namespace

SlurmPlan plan_slurm(const Campaign& cp, const std::vector<std::size_t>& cases, const SlurmOptions& opt,
                     const fs::path& dir, const std::string& stamp) {
  check_script_values(cp, opt);
  const int cpus = cpus_of(cp, opt);
  SlurmPlan plan;
  if ((plan.shared = plan_shared_beds(cp, cases, opt, cpus))) {
    plan.shared->script = dir / fmt::format("{}-{}-shared-beds.sh", cp.name, stamp);
    plan.shared->text = header(cp, opt, *plan.shared, cpus, "shared-beds") + bed_body("--shared ");
  }
  if ((plan.beds = plan_beds(cp, cases, opt, cpus, plan.shared.has_value()))) {
    plan.beds->script = dir / fmt::format("{}-{}-beds.sh", cp.name, stamp);
    plan.beds->text = header(cp, opt, *plan.beds, cpus, "beds") + bed_body(plan.shared ? "--no-shared-pour " : "");
  }
  // Cases, grouped by limit, the longest case first within each array.
  std::map<int, std::vector<std::size_t>> by_limit;
  for (std::size_t i : cases) by_limit[case_time_limit(cp.cases[i], opt, cpus)].push_back(i);
  for (auto& [limit, idx] : by_limit) {
    std::stable_sort(idx.begin(), idx.end(), [&](auto a, auto b) { return cp.cases[a].cost > cp.cases[b].cost; });
    // Slurm's MaxArraySize is 1001 by default: larger groups become several arrays.
    for (std::size_t from = 0; from < idx.size(); from += kMaxArrayTasks) {
      ArrayJob j;
      j.time_limit = limit;
      j.warn = warn_seconds(limit, opt);
      j.cases.assign(idx.begin() + static_cast<long>(from),
                     idx.begin() + static_cast<long>(std::min(idx.size(), from + kMaxArrayTasks)));
      for (std::size_t i : j.cases) j.items.push_back(cp.cases[i].dir);
      std::string tag = fmt::format("{}m", (limit + 59) / 60);
      if (idx.size() > kMaxArrayTasks) tag += fmt::format("-{}", from / kMaxArrayTasks);
      j.script = dir / fmt::format("{}-{}-cases-{}.sh", cp.name, stamp, tag);
      j.text = header(cp, opt, j, cpus, "cases-" + tag) + case_body(opt);
      plan.cases.push_back(std::move(j));
    }
  }
  return plan;
}

}  // namespace dragdem::campaign
