// `rotrax plot LOG.csv -o FILE.png|.svg`: draws a `rotrax run --log` file with gnuplot (Debian's
// gnuplot-nox): Euler angles, angular velocity, joint commands against measurements, tracking
// error, over loop time. The CSV header is checked first; a bad file exits 2.
//
// No input text can become gnuplot input. The log is read and checked here and handed to
// gnuplot as a `$DATA` heredoc block of numbers formatted here (nothing of the file's text is
// passed on); the log's file name and the output's file name never appear in the script (gnuplot
// writes the picture to its standard output, which is the output's temporary file); gnuplot is
// started without a shell. The only user text in the script is the title and the axis names in
// the legend, each in a gnuplot single-quoted string: there no backslash escape, no `@` macro and
// no backquote substitution is performed (gnuplot manual, "quote marks", "substitution"), a quote
// is written twice, control characters (which could end the line and start a command) are
// replaced by their \xHH spelling, and the terminal is `noenhanced`, so the text is drawn as is.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output_file.hpp"
#include "rotrax/io/input.hpp"
#include "text_io.hpp"

extern char** environ;

namespace rotrax::app {

namespace {

struct PlotOptions {
  std::string log;
  std::string output;
  std::string title;
};

constexpr std::size_t kMaxPlotAxes = 16;
constexpr std::size_t kMaxTitle = 200;  // characters of the title drawn

// `text` as a gnuplot single-quoted string (see the file comment): control characters and DEL
// become \xHH (shown literally, as backslashes are not escapes here), a quote is doubled.
std::string gnuplot_string(const std::string& text) {
  std::string out = "'";
  std::size_t n = 0;
  for (const char ch : text) {
    if (++n > kMaxTitle) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else if (ch == '\'') {
      out += "''";
    } else {
      out += ch;
    }
  }
  return out + "'";
}

// An axis name from the log's header, for the legend: letters, digits and _ . + - kept, any
// other byte shown as '?', at most 32 characters.
std::string axis_label(const std::string& name) {
  std::string out;
  for (const char c : name.substr(0, 32)) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '.' || c == '+' || c == '-';
    out += ok ? c : '?';
  }
  return out;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cols;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string c = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!c.empty() && c.back() == '\r') c.pop_back();
    cols.push_back(std::move(c));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cols;
}

struct LogData {
  std::vector<std::string> axes;
  std::string block;  // rows of numbers: time, euler1..3, omega_x..z, then cmd, pos, err per axis
  std::size_t rows = 0;
};

// Reads and checks the log; throws io::InputError (exit 2) naming the line and the column.
LogData read_log(const std::string& path) {
  io::Input in(path, io::kPlotLogCap, "the log");
  const std::string& name = in.name();
  std::string header;
  if (!in.getline(header)) {
    in.check();
    throw io::InputError(name + ":1: the file is empty (expected the header of a `rotrax run --log` file)");
  }
  const auto cols = split_csv(header);
  std::map<std::string, std::size_t> index;  // 0-based
  for (std::size_t i = 0; i < cols.size(); ++i) index.emplace(cols[i], i);
  for (const char* c : {"time", "euler1", "euler2", "euler3", "omega_x", "omega_y", "omega_z"}) {
    if (!index.count(c)) {
      throw io::InputError(name + ":1: column '" + c + "' missing (expected the header of a `rotrax run --log` file)");
    }
  }
  LogData d;
  std::vector<std::size_t> use;
  for (const char* c : {"time", "euler1", "euler2", "euler3", "omega_x", "omega_y", "omega_z"}) use.push_back(index[c]);
  for (const auto& c : cols) {
    if (c.rfind("cmd_", 0) != 0) continue;
    const std::string a = c.substr(4);
    if (!index.count("pos_" + a) || !index.count("err_" + a)) continue;
    if (d.axes.size() == kMaxPlotAxes) {
      throw io::InputError(name + ":1: more than " + std::to_string(kMaxPlotAxes) + " axes (cmd_, pos_, err_ columns)");
    }
    d.axes.push_back(a);
    for (const std::string& k : {"cmd_" + a, "pos_" + a, "err_" + a}) use.push_back(index[k]);
  }
  std::string line;
  std::size_t line_no = 1;
  while (in.getline(line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto fields = split_csv(line);
    if (fields.size() != cols.size()) {
      throw io::InputError(name + ":" + std::to_string(line_no) + ": expected " + std::to_string(cols.size()) +
                           " fields as in the header, got " + std::to_string(fields.size()));
    }
    for (std::size_t k = 0; k < use.size(); ++k) {
      const std::string& f = fields[use[k]];
      const std::optional<double> v = parse_double(f);
      if (!v && f != "nan" && f != "-nan" && f != "inf" && f != "-inf") {
        throw io::InputError(name + ":" + std::to_string(line_no) + ": column '" + cols[use[k]] +
                             "': expected a number, got " + io::excerpt(f));
      }
      d.block += k ? "," : "";
      d.block += v ? format_double(*v) : std::string("NaN");  // NaN: a gap in the line
    }
    d.block += '\n';
    ++d.rows;
  }
  in.check();
  if (d.rows == 0) throw io::InputError(name + ": no data rows");
  return d;
}

std::string script(const PlotOptions& opt, const LogData& d, const std::string& terminal) {
  const std::string title =
      opt.title.empty() ? "rotrax run: " + std::filesystem::path(opt.log).filename().string() : opt.title;
  std::ostringstream g;
  g << "$DATA << EOD\n" << d.block << "EOD\n";
  g << "set terminal " << terminal << "\n"
    << "set datafile separator comma\n"
    << "set grid lc rgb '#dddddd'\n"
    << "set key outside right top vertical\n"
    << "set lmargin 12\nset rmargin 24\n"
    << "set multiplot layout 4,1 title " << gnuplot_string(title) << " font ',14'\n";
  // 1. Euler angles of the setpoint [deg].
  g << "set title 'orientation setpoint (Euler angles)'\nset ylabel 'angle [deg]'\nunset xlabel\n"
    << "plot $DATA using 1:($2*180/pi) with lines title 'angle 1', "
    << "$DATA using 1:($3*180/pi) with lines title 'angle 2', "
    << "$DATA using 1:($4*180/pi) with lines title 'angle 3'\n";
  // 2. Angular velocity [rad/s].
  g << "set title 'angular velocity setpoint (world frame)'\nset ylabel 'omega [rad/s]'\n"
    << "plot $DATA using 1:5 with lines title 'x', $DATA using 1:6 with lines title 'y', "
    << "$DATA using 1:7 with lines title 'z'\n";
  // 3. Joint commands (solid) against measurements (dashed) [deg]; 4. tracking error [mrad].
  g << "set title 'axes: command (solid) and measured (dashed)'\nset ylabel 'position [deg]'\n";
  if (d.axes.empty()) {
    g << "unset key\nplot 0 notitle\nset key\n";
  } else {
    g << "plot ";
    for (std::size_t i = 0; i < d.axes.size(); ++i) {
      const std::string a = axis_label(d.axes[i]);
      g << (i ? ", " : "") << "$DATA using 1:($" << 8 + 3 * i << "*180/pi) with lines lc " << i + 1 << " dt 1 title "
        << gnuplot_string(a + " command") << ", $DATA using 1:($" << 9 + 3 * i << "*180/pi) with lines lc " << i + 1
        << " dt 2 title " << gnuplot_string(a + " measured");
    }
    g << "\n";
  }
  g << "set title 'tracking error (command - measured)'\nset ylabel 'error [mrad]'\nset xlabel 'loop time [s]'\n";
  if (d.axes.empty()) {
    g << "unset key\nplot 0 notitle\n";
  } else {
    g << "plot ";
    for (std::size_t i = 0; i < d.axes.size(); ++i) {
      g << (i ? ", " : "") << "$DATA using 1:($" << 10 + 3 * i << "*1000) with lines lc " << i + 1 << " title "
        << gnuplot_string(axis_label(d.axes[i]));
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

// Runs gnuplot (no shell) with `text` as its standard input and `out_path` as its standard
// output; returns its exit status, or -1 when it could not be started (errno set).
int run_gnuplot(const std::string& text, const std::filesystem::path& out_path) {
  std::unique_ptr<FILE, int (*)(FILE*)> in(std::tmpfile(), std::fclose);
  if (!in) return -1;
  if (std::fwrite(text.data(), 1, text.size(), in.get()) != text.size() || std::fflush(in.get()) != 0) return -1;
  std::rewind(in.get());
  const int out = ::open(out_path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (out < 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fileno(in.get()), STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out, STDOUT_FILENO);
  char arg0[] = "gnuplot";
  char* argv[] = {arg0, nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out);
  if (rc != 0) {
    errno = rc;
    return -1;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int plot(const PlotOptions& opt) {
  std::string terminal;
  const auto ends_with = [&](const char* ext) {
    const std::string e(ext);
    return opt.output.size() > e.size() && opt.output.compare(opt.output.size() - e.size(), e.size(), e) == 0;
  };
  if (ends_with(".png")) {
    terminal = "pngcairo noenhanced size 1400,1500 font 'DejaVu Sans,11' linewidth 1.5";
  } else if (ends_with(".svg")) {
    terminal = "svg noenhanced size 1400,1500 font 'DejaVu Sans,11' dynamic background rgb 'white'";
  }
  std::optional<OutputFile> out;
  LogData data;
  try {
    data = read_log(opt.log);
    if (terminal.empty()) {
      throw OutputPathError("-o: expected a file name ending in .png or .svg, got " + io::excerpt(opt.output));
    }
    check_distinct({{"the log", opt.log}}, {{"-o", opt.output}});
    out.emplace(opt.output, "-o");
  } catch (const std::exception& e) {
    std::cerr << "rotrax plot: " << e.what() << '\n';
    return 2;
  }
  const int status = run_gnuplot(script(opt, data, terminal), out->hand_over());
  if (status < 0) {
    std::cerr << "rotrax plot: cannot start gnuplot (Debian package gnuplot-nox): " << std::strerror(errno) << '\n';
    return 2;
  }
  if (status != 0) {
    std::cerr << "rotrax plot: gnuplot failed (status " << status << ")\n";
    return 2;
  }
  try {
    out->commit();
  } catch (const std::exception& e) {
    std::cerr << "rotrax plot: " << e.what() << '\n';
    return 1;
  }
  std::cout << "rotrax plot: wrote " << io::show_path(opt.output) << '\n';
  return 0;
}

}  // namespace

void add_plot_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand("plot", "Plot a `rotrax run --log` CSV (gnuplot) to PNG or SVG");
  cmd->add_option("log", opt->log, "Log file written by rotrax run --log")->required();
  cmd->add_option("-o,--output", opt->output, "Picture to write: FILE.png or FILE.svg")->required();
  cmd->add_option("--title", opt->title, "Title (default: rotrax run: and the log's file name)");
  cmd->callback([opt, &exit_code] { exit_code = plot(*opt); });
}

}  // namespace rotrax::app
