// `rotrax plot LOG.csv -o FILE.png|.svg`: draws a `rotrax run --log` file with gnuplot (Debian's
// gnuplot-nox): Euler angles, angular velocity, joint commands against measurements, tracking
// error, over loop time. The CSV header is checked first; a bad file exits 2.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

namespace rotrax::app {

namespace {

struct PlotOptions {
  std::string log;
  std::string output;
  std::string title;
};

// gnuplot single-quoted string: a quote is written twice.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::vector<std::string> split_header(const std::string& line) {
  std::vector<std::string> cols;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) {
    if (!c.empty() && c.back() == '\r') c.pop_back();
    cols.push_back(c);
  }
  return cols;
}

int plot(const PlotOptions& opt) {
  std::ifstream in(opt.log);
  if (!in) {
    std::cerr << "rotrax plot: cannot read '" << opt.log << "'\n";
    return 2;
  }
  std::string header;
  std::getline(in, header);
  const auto cols = split_header(header);
  std::map<std::string, std::size_t> index;  // 1-based gnuplot column numbers
  for (std::size_t i = 0; i < cols.size(); ++i) index[cols[i]] = i + 1;
  for (const char* c : {"time", "euler1", "euler2", "euler3", "omega_x", "omega_y", "omega_z"}) {
    if (!index.count(c)) {
      std::cerr << "rotrax plot: " << opt.log << ":1: column '" << c
                << "' missing (expected the header of a `rotrax run --log` file)\n";
      return 2;
    }
  }
  std::vector<std::string> axes;
  for (const auto& c : cols) {
    if (c.rfind("cmd_", 0) == 0 && index.count("pos_" + c.substr(4)) && index.count("err_" + c.substr(4))) {
      axes.push_back(c.substr(4));
    }
  }
  std::string row;
  if (!std::getline(in, row)) {
    std::cerr << "rotrax plot: " << opt.log << ": no data rows\n";
    return 2;
  }

  std::string terminal;
  const auto ends_with = [&](const char* ext) {
    const std::string e(ext);
    return opt.output.size() > e.size() && opt.output.compare(opt.output.size() - e.size(), e.size(), e) == 0;
  };
  if (ends_with(".png")) {
    terminal = "pngcairo size 1400,1500 font 'DejaVu Sans,11' linewidth 1.5";
  } else if (ends_with(".svg")) {
    terminal = "svg size 1400,1500 font 'DejaVu Sans,11' dynamic background rgb 'white'";
  } else {
    std::cerr << "rotrax plot: -o: expected a file name ending in .png or .svg, got '" << opt.output << "'\n";
    return 2;
  }

  const std::string data = quoted(opt.log);
  const std::string t = std::to_string(index["time"]);
  std::ostringstream g;
  g << "set terminal " << terminal << "\n"
    << "set output " << quoted(opt.output) << "\n"
    << "set datafile separator comma\n"
    << "set grid lc rgb '#dddddd'\n"
    << "set key outside right top vertical\n"
    << "set lmargin 12\nset rmargin 24\n"
    << "set multiplot layout 4,1 title "
    << quoted(opt.title.empty() ? "rotrax run: " + std::filesystem::path(opt.log).filename().string() : opt.title)
    << " font ',14'\n";
  // 1. Euler angles of the setpoint [deg].
  g << "set title 'orientation setpoint (Euler angles)'\nset ylabel 'angle [deg]'\nunset xlabel\n"
    << "plot " << data << " every ::1 using " << t << ":($" << index["euler1"] << "*180/pi) with lines title 'angle 1', "
    << "'' every ::1 using " << t << ":($" << index["euler2"] << "*180/pi) with lines title 'angle 2', "
    << "'' every ::1 using " << t << ":($" << index["euler3"] << "*180/pi) with lines title 'angle 3'\n";
  // 2. Angular velocity [rad/s].
  g << "set title 'angular velocity setpoint (world frame)'\nset ylabel 'omega [rad/s]'\n"
    << "plot " << data << " every ::1 using " << t << ":" << index["omega_x"] << " with lines title 'x', "
    << "'' every ::1 using " << t << ":" << index["omega_y"] << " with lines title 'y', "
    << "'' every ::1 using " << t << ":" << index["omega_z"] << " with lines title 'z'\n";
  // 3. Joint commands (solid) against measurements (dashed) [deg].
  g << "set title 'axes: command (solid) and measured (dashed)'\nset ylabel 'position [deg]'\n";
  if (axes.empty()) {
    g << "unset key\nplot 0 notitle\nset key\n";
  } else {
    g << "plot ";
    for (std::size_t i = 0; i < axes.size(); ++i) {
      const auto& a = axes[i];
      g << (i ? ", " : "") << data << " every ::1 using " << t << ":($" << index["cmd_" + a]
        << "*180/pi) with lines lc " << i + 1 << " dt 1 title " << quoted(a + " command") << ", " << data
        << " every ::1 using " << t << ":($" << index["pos_" + a] << "*180/pi) with lines lc " << i + 1
        << " dt 2 title " << quoted(a + " measured");
    }
    g << "\n";
  }
  // 4. Tracking error [mrad].
  g << "set title 'tracking error (command - measured)'\nset ylabel 'error [mrad]'\nset xlabel 'loop time [s]'\n";
  if (axes.empty()) {
    g << "unset key\nplot 0 notitle\n";
  } else {
    g << "plot ";
    for (std::size_t i = 0; i < axes.size(); ++i) {
      g << (i ? ", " : "") << data << " every ::1 using " << t << ":($" << index["err_" + axes[i]]
        << "*1000) with lines lc " << i + 1 << " title " << quoted(axes[i]);
    }
    g << "\n";
  }
  g << "unset multiplot\nset output\n";

  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen("gnuplot", "w"), pclose);
  if (!pipe) {
    std::cerr << "rotrax plot: cannot start gnuplot (Debian package gnuplot-nox)\n";
    return 2;
  }
  const std::string script = g.str();
  std::fwrite(script.data(), 1, script.size(), pipe.get());
  const int status = pclose(pipe.release());
  if (status != 0) {
    std::cerr << "rotrax plot: gnuplot failed (status " << status << ")\n";
    return 2;
  }
  std::cout << "rotrax plot: wrote " << opt.output << '\n';
  return 0;
}

}  // namespace

void add_plot_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand("plot", "Plot a `rotrax run --log` CSV (gnuplot) to PNG or SVG");
  cmd->add_option("log", opt->log, "Log file written by rotrax run --log")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", opt->output, "Picture to write: FILE.png or FILE.svg")->required();
  cmd->add_option("--title", opt->title, "Title (default: rotrax run: and the log's file name)");
  cmd->callback([opt, &exit_code] { exit_code = plot(*opt); });
}

}  // namespace rotrax::app
