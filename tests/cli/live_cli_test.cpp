// triax live end to end: a simulated tumble through a FIFO, standard input with a board's
// garbage in it, a file that stops growing, a hemisphere never covered, and the terminal
// view in a pseudo-terminal, ended by Ctrl-C.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>

#include "test_helpers.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/recording.hpp"

namespace triax {
namespace {

using test::run;
using test::TempDir;

using test::kTriax;

std::size_t lines_of(const std::string& path) {
  const std::string text = test::read_text(path);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// A simulated 300 s tumble of the magnetometer (30000 rows: t, mx, my, mz).
std::string simulate_tumble(const TempDir& dir, const std::string& name, int seed) {
  const auto rec = dir.file(name + ".csv"), truth = dir.file(name + ".truth.json");
  EXPECT_EQ(run(fmt::format("{} simulate tumble --seed {} --sensors mag --duration 300 -o {} --truth {}", kTriax, seed,
                            rec, truth)),
            0);
  return rec;
}

// The same tumble without the samples whose true field direction has z < 0.
std::string upper_half(const TempDir& dir, const std::string& rec) {
  io::LoadOptions o;
  o.required = {Sensor::magnetometer};
  auto r = io::load_recording(rec, o);
  auto truth = io::read_calibration(rec.substr(0, rec.size() - 4) + ".truth.json");
  EXPECT_TRUE(r && truth);
  const Calibration& t = *(*truth)[Sensor::magnetometer];
  std::string text = "mx,my,mz\n";
  const Eigen::Matrix3Xd& x = (*r)[Sensor::magnetometer];
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    if (t.apply(x.col(i)).z() > 0) text += fmt::format("{},{},{}\n", x(0, i), x(1, i), x(2, i));
  }
  return dir.write("upper.csv", text);
}

std::string make_fifo(const TempDir& dir) {
  const auto path = dir.file("stream");
  EXPECT_EQ(::mkfifo(path.c_str(), 0600), 0);
  return path;
}

// Writes `text` into a FIFO as a device would: `lines_per_second`, then holds it open until
// released (a board still connected) or closes it at once.
class PacedWriter {
 public:
  PacedWriter(const std::string& fifo, std::string text, int lines_per_second, bool hold)
      : thread_([this, fifo, text = std::move(text), lines_per_second, hold] {
          std::signal(SIGPIPE, SIG_IGN);  // the reader may go first
          const int fd = ::open(fifo.c_str(), O_WRONLY);
          if (fd < 0) return;
          const auto start = std::chrono::steady_clock::now();
          std::size_t at = 0, lines = 0;
          while (at < text.size() && !release_) {
            std::size_t end = at;
            for (int k = 0; k < lines_per_second / 100 && end < text.size(); ++k) end = text.find('\n', end) + 1;
            if (::write(fd, text.data() + at, end - at) != static_cast<ssize_t>(end - at)) break;
            at = end;
            lines += static_cast<std::size_t>(lines_per_second / 100);
            std::this_thread::sleep_until(start + std::chrono::milliseconds(10 * lines * 100 / lines_per_second));
          }
          while (hold && !release_) std::this_thread::sleep_for(std::chrono::milliseconds(20));
          ::close(fd);
        }) {}
  ~PacedWriter() {
    release_ = true;
    thread_.join();
  }
  void release() { release_ = true; }

 private:
  std::atomic<bool> release_{false};
  std::thread thread_;
};

// `rec` streamed into `triax live --sensor SENSOR --until-determined` through a FIFO at
// `rate` rows a second: it must stop determined (exit 0) before the recording ends, and its
// CAL.json (`cal`) be calibrate SENSOR's on the rows it saved (`saved`). Its output.
std::string live_until_determined(const TempDir& dir, const std::string& sensor, const std::string& rec, int rate,
                                  const std::string& cal, const std::string& saved) {
  const auto fifo = make_fifo(dir);
  PacedWriter writer(fifo, test::read_text(rec), rate, false);
  std::string out;
  EXPECT_EQ(run(fmt::format("{} live --sensor {} --input {} --until-determined --save {} -o {}", kTriax, sensor, fifo,
                            saved, cal),
                &out),
            0)
      << out;
  writer.release();
  EXPECT_NE(out.find("live: the model is determined"), std::string::npos) << out;
  EXPECT_NE(out.find("\n  determined\n"), std::string::npos) << out;
  EXPECT_LT(lines_of(saved), lines_of(rec)) << "it stopped once determined";
  const auto again = dir.file("again.json");
  std::string calibrated;
  EXPECT_EQ(run(fmt::format("{} calibrate {} {} -o {}", kTriax, sensor, saved, again), &calibrated), 0) << calibrated;
  EXPECT_EQ(test::read_text(cal), test::read_text(again));
  return out;
}

// The acceptance test: fed at 2000 samples a second, it stops once determined, long before
// the recording ends, and its CAL.json is calibrate mag's on the samples it saved.
TEST(LiveCli, StopsOnceDeterminedWithCalibrateMagsResult) {
  TempDir dir;
  const auto rec = simulate_tumble(dir, "tumble", 3);
  const auto cal = dir.file("live.json"), saved = dir.file("saved.csv");
  live_until_determined(dir, "mag", rec, 2000, cal, saved);
  EXPECT_LT(lines_of(saved), lines_of(rec) / 2) << "it stopped once determined, long before the end";
  EXPECT_GT(lines_of(saved), 1000u);
}

TEST(LiveCli, AMissingHemisphereIsNeverDeterminedAndNamed) {
  TempDir dir;
  const auto upper = upper_half(dir, simulate_tumble(dir, "tumble", 5));
  const auto fifo = make_fifo(dir), cal = dir.file("live.json");
  std::string out;
  const int status = run(fmt::format("(cat {} > {} 2>/dev/null &); {} live --input {} --until-determined -o {}", upper,
                                     fifo, kTriax, fifo, cal),
                         &out);
  EXPECT_EQ(status, 3) << "written, but not determined: " << out;
  EXPECT_EQ(out.find("\n  determined\n"), std::string::npos) << out;
  EXPECT_EQ(out.find("the model is determined"), std::string::npos) << out;
  EXPECT_NE(out.find("not determined: coverage"), std::string::npos) << out;
  EXPECT_NE(out.find("still missing: turn so that -z points along the field"), std::string::npos) << out;
  EXPECT_TRUE(io::read_calibration(cal)) << "the best fit so far is written";
}

// A board on standard input: its banner, a line cut by a reset, its header again. They
// are skipped and counted, and the result is calibrate mag's on the rows kept.
TEST(LiveCli, GarbageOnStandardInputIsSkippedAndCounted) {
  TempDir dir;
  const std::string tumble = test::read_text(simulate_tumble(dir, "tumble", 7));
  std::string text = "booting IMU v1.2\n";
  std::size_t pos = 0, line = 0;
  while (pos < tumble.size()) {
    const std::size_t end = tumble.find('\n', pos);
    const std::string row = tumble.substr(pos, end - pos);
    pos = end + 1;
    text += row + "\n";
    if (++line == 9000)
      text += row.substr(0, row.size() / 2) + "\nbooting IMU v1.2\n" + tumble.substr(0, tumble.find('\n')) + "\n";
  }
  const auto input = dir.write("garbled.csv", text);
  const auto cal = dir.file("live.json"), saved = dir.file("saved.csv");
  std::string out;
  ASSERT_EQ(run(fmt::format("{} live -o {} --save {} < {}", kTriax, cal, saved, input), &out), 0) << out;
  EXPECT_NE(out.find("live: standard input ended: 30000 samples, 4 lines passed over"), std::string::npos) << out;
  EXPECT_EQ(lines_of(saved), 30001u);  // the header and every whole row
  const auto again = dir.file("again.json");
  ASSERT_EQ(run(fmt::format("{} calibrate mag {} -o {}", kTriax, saved, again), &out), 0) << out;
  EXPECT_EQ(test::read_text(cal), test::read_text(again));
}

TEST(LiveCli, AStreamThatStopsIsReported) {
  TempDir dir;
  const auto rec = simulate_tumble(dir, "tumble", 2), cal = dir.file("live.json");
  std::string out;
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run(fmt::format("{} live --input {} --timeout 1 -o {}", kTriax, rec, cal), &out), 0) << out;
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::seconds(1)) << "a file is followed as it grows";
  EXPECT_NE(out.find(fmt::format("live: nothing from {} for 1 s: the stream stopped: 30000 samples", rec)),
            std::string::npos)
      << out;
  EXPECT_TRUE(io::read_calibration(cal));
}

TEST(LiveCli, BadInputIsRefused) {
  TempDir dir;
  std::string out;
  EXPECT_EQ(run(fmt::format("{} live --input {} -o {}", kTriax, dir.file("absent"), dir.file("c.json")), &out), 2);
  EXPECT_NE(out.find(dir.file("absent") + ": cannot open: No such file or directory"), std::string::npos) << out;
  EXPECT_EQ(run(fmt::format("{} live --sensor gyro -o {} < /dev/null", kTriax, dir.file("c.json")), &out), 2);
  EXPECT_NE(out.find("--sensor gyro: expected mag, accel or imu"), std::string::npos) << out;
  EXPECT_EQ(run(fmt::format("{} live --format json -o {} < /dev/null", kTriax, dir.file("c.json")), &out), 2);
  EXPECT_NE(out.find("--format json: expected auto, csv, semicolon, tsv or whitespace"), std::string::npos) << out;
  std::string accel = "ax,ay,az\n";
  for (int i = 0; i < 200; ++i) accel += "ax,ay,az\n";
  const auto a = dir.write("accel.csv", accel);
  EXPECT_EQ(run(fmt::format("{} live -o {} < {}", kTriax, dir.file("c.json"), a), &out), 2);
  EXPECT_NE(out.find("standard input: no line among the first 100 names the magnetometer's columns"), std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.json")));
  // Too few samples for any fit: the reason, and no CAL.json.
  const auto few = dir.write("few.csv", "mx,my,mz\n1,2,3\n4,5,6\n");
  EXPECT_EQ(run(fmt::format("{} live -o {} < {}", kTriax, dir.file("c.json"), few), &out), 2);
  EXPECT_NE(out.find("only 2 magnetometer samples"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.json")));
}

// The terminal view in a pseudo-terminal: redrawn in place, the coverage map and where to
// turn; Ctrl-C ends it with the best fit so far and what is still missing.
TEST(LiveCli, TerminalViewInAPseudoTerminalEndsOnCtrlC) {
  TempDir dir;
  const auto upper = upper_half(dir, simulate_tumble(dir, "tumble", 9));
  const auto fifo = make_fifo(dir), cal = dir.file("live.json");
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl(kTriax.c_str(), kTriax.c_str(), "live", "--input", fifo.c_str(), "-o", cal.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The stream: every row, then held open (a board still connected, its user gone).
  PacedWriter writer(fifo, test::read_text(upper), 20000, true);
  std::string screen;
  const auto read_for = [&](std::chrono::seconds limit, const std::function<bool()>& enough) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    char buffer[4096];
    while (!enough() && std::chrono::steady_clock::now() < deadline) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = ::read(master, buffer, sizeof buffer);
      if (n <= 0) break;  // the child has gone
      screen.append(buffer, static_cast<std::size_t>(n));
    }
  };
  // Seen once all rows are in: the map, a fit, and the advice.
  read_for(std::chrono::seconds(120), [&] {
    return screen.find(fmt::format("{} samples", lines_of(upper) - 1)) != std::string::npos &&
           screen.find("next: turn so that -z points along the field") != std::string::npos;
  });
  EXPECT_NE(screen.find("\033[2K"), std::string::npos) << "redrawn in place";
  EXPECT_NE(screen.find("F\033[2Ktriax live: " + fifo), std::string::npos) << "back up to the view's top";
  EXPECT_NE(screen.find(" +80 "), std::string::npos) << "the coverage map";
  EXPECT_NE(screen.find("model full"), std::string::npos);
  EXPECT_NE(screen.find("not yet: coverage"), std::string::npos);
  ::kill(pid, SIGINT);
  read_for(std::chrono::seconds(60), [] { return false; });
  int status = 0;
  ::waitpid(pid, &status, 0);
  writer.release();
  ::close(master);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << screen;
  EXPECT_NE(screen.find("live: interrupted: "), std::string::npos) << screen;
  EXPECT_NE(screen.find("still missing: turn so that -z points along the field"), std::string::npos) << screen;
  EXPECT_TRUE(io::read_calibration(cal)) << "the best fit so far is written";
}

}  // namespace
}  // namespace triax

namespace triax {
namespace {

// A serial device: a pseudo-terminal's slave stands in for /dev/ttyUSB0. triax live sets it
// raw at the baud asked, reads the board's lines through it, and ends when the board goes.
TEST(LiveCli, ASerialDeviceIsSetRawAndRead) {
  TempDir dir;
  const auto rec = simulate_tumble(dir, "tumble", 4);
  const auto cal = dir.file("live.json"), saved = dir.file("saved.csv");
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  const std::string device = name;
  ::fcntl(master, F_SETFD, FD_CLOEXEC);  // the board's end is the test's alone
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  std::string out;
  std::thread board([&] {
    // Once the port is raw (triax live has opened it), the board sends every row.
    termios t{};
    for (int k = 0; k < 500; ++k) {
      if (::tcgetattr(slave, &t) == 0 && !(t.c_lflag & ICANON) && cfgetispeed(&t) == B57600) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const std::string text = test::read_text(rec);
    for (std::size_t at = 0; at < text.size();) {
      const ssize_t n = ::write(master, text.data() + at, std::min<std::size_t>(4096, text.size() - at));
      if (n <= 0) break;
      at += static_cast<std::size_t>(n);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last bytes read
    ::close(master);                                              // unplugged
  });
  const int status =
      run(fmt::format("{} live --input {} --baud 57600 --save {} -o {}", kTriax, device, saved, cal), &out);
  board.join();
  ::close(slave);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find(fmt::format("live: {} ended: 30000 samples, 0 lines passed over", device)), std::string::npos)
      << out;
  const auto again = dir.file("again.json");
  ASSERT_EQ(run(fmt::format("{} calibrate mag {} -o {}", kTriax, saved, again), &out), 0) << out;
  EXPECT_EQ(test::read_text(cal), test::read_text(again));
  // A baud rate no UART takes is refused before anything is read.
  EXPECT_EQ(run(fmt::format("{} live --input {} --baud 12345 -o {}", kTriax, rec, cal), &out), 2);
  EXPECT_NE(out.find("--baud 12345: expected one of 9600"), std::string::npos) << out;
}

// --export writes the autopilot's file as triax export would from the CAL.json.
TEST(LiveCli, ExportsForTheAutopilot) {
  TempDir dir;
  const auto rec = simulate_tumble(dir, "tumble", 6);
  const auto cal = dir.file("live.json"), params = dir.file("mag.params"), again = dir.file("again.params");
  std::string out;
  ASSERT_EQ(
      run(fmt::format("{} live -o {} --export px4 --export-file {} --mag-raw-unit uT < {}", kTriax, cal, params, rec),
          &out),
      0)
      << out;
  ASSERT_EQ(run(fmt::format("{} export px4 {} -o {}", kTriax, cal, again), &out), 0) << out;
  EXPECT_EQ(test::read_text(params), test::read_text(again));
  EXPECT_NE(test::read_text(params).find("CAL_MAG0_XOFF"), std::string::npos);
}

}  // namespace
}  // namespace triax

namespace triax {
namespace {

// CR alone ends a line on a live stream (a board's println with "\r"), as do CR LF and LF:
// the same samples and the same line numbers either way.
TEST(LiveCli, LinesEndInLfCrLfOrCrAlone) {
  TempDir dir;
  const std::string text = test::read_text(simulate_tumble(dir, "tumble", 8));
  std::string crlf, cr;
  for (char c : text) {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    cr += c == '\n' ? '\r' : c;
  }
  const auto lf_cal = dir.file("lf.json"), crlf_cal = dir.file("crlf.json"), cr_cal = dir.file("cr.json");
  std::string out;
  ASSERT_EQ(run(fmt::format("{} live -o {} --quiet < {}", kTriax, lf_cal, dir.write("lf.csv", text)), &out), 0) << out;
  ASSERT_EQ(run(fmt::format("{} live -o {} --quiet < {}", kTriax, crlf_cal, dir.write("crlf.csv", crlf)), &out), 0)
      << out;
  ASSERT_EQ(run(fmt::format("{} live -o {} --quiet < {}", kTriax, cr_cal, dir.write("cr.csv", cr)), &out), 0) << out;
  EXPECT_NE(out.find("ended: 30000 samples, 0 lines passed over"), std::string::npos) << out;
  // The CAL.json record their input: standard input each time.
  EXPECT_EQ(test::read_text(lf_cal), test::read_text(crlf_cal));
  EXPECT_EQ(test::read_text(lf_cal), test::read_text(cr_cal));
  for (const std::string& ending : {std::string("\n"), std::string("\r\n"), std::string("\r")}) {
    std::string lines = "mx,my,mz" + ending + "1,2,3" + ending + "4,5" + ending;
    for (int i = 0; i < 3; ++i) lines += "7,8,9" + ending;
    run(fmt::format("{} live -o {} --quiet < {}", kTriax, dir.file("x.json"), dir.write("short.csv", lines)), &out);
    EXPECT_NE(out.find("1 line passed over (the last: line 3: found 2 fields, expected 3)"), std::string::npos) << out;
  }
}

}  // namespace
}  // namespace triax

namespace triax {
namespace {

// 30 random still poses of the accelerometer (t, ax, ay, az at 100 Hz: 3 s still, 2 s turning).
std::string simulate_poses(const TempDir& dir, const std::string& name, int seed) {
  const auto rec = dir.file(name + ".csv"), truth = dir.file(name + ".truth.json");
  EXPECT_EQ(run(fmt::format("{} simulate multi-position --seed {} --poses 30 --sensors accel -o {} --truth {}", kTriax,
                            seed, rec, truth)),
            0);
  return rec;
}

// The accelerometer's acceptance test: poses streamed at 2000 rows a second, it stops once
// determined, before the recording ends, with calibrate accel's result on the rows it saved,
// and the offset within four of its standard errors of the truth.
TEST(LiveCli, AccelStopsOnceDeterminedWithCalibrateAccelsResult) {
  TempDir dir;
  const auto rec = simulate_poses(dir, "poses", 11);
  const auto cal = dir.file("live.json"), saved = dir.file("saved.csv");
  const std::string out = live_until_determined(dir, "accel", rec, 2000, cal, saved);
  // The progress lines (not a terminal): the poses, the fit and what is lacking.
  EXPECT_NE(out.find(" still poses, method norm, tilt error "), std::string::npos) << out;
  EXPECT_NE(out.find("not yet: no still pose with "), std::string::npos) << out;
  EXPECT_EQ(test::read_text(saved).substr(0, 12), "t,ax,ay,az\n0");
  auto got = io::read_calibration(cal);
  auto truth = io::read_calibration(dir.file("poses.truth.json"));
  ASSERT_TRUE(got && truth);
  const Calibration& g = *(*got)[Sensor::accelerometer];
  const Calibration& t = *(*truth)[Sensor::accelerometer];
  ASSERT_TRUE(g.b_std);
  for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(g.b[k] - t.b[k]), 4 * (*g.b_std)[k]) << k;
}

// Poses that never have -z up (every row with -z within 60 deg of up left out): never
// determined, and the face named, both as lacking and as the pose to hold next.
TEST(LiveCli, AccelFaceNeverUpIsNamed) {
  TempDir dir;
  const auto rec = simulate_poses(dir, "poses", 5);
  io::LoadOptions o;
  o.required = {Sensor::accelerometer};
  auto r = io::load_recording(rec, o);
  auto truth = io::read_calibration(dir.file("poses.truth.json"));
  ASSERT_TRUE(r && truth);
  const Calibration& t = *(*truth)[Sensor::accelerometer];
  const Eigen::Matrix3Xd& a = (*r)[Sensor::accelerometer];
  std::string text = "t,ax,ay,az\n";
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    if (t.apply(a.col(i)).z() > -0.5) {
      text += fmt::format("{},{},{},{}\n", static_cast<double>(r->t_ns[static_cast<std::size_t>(i)]) * 1e-9, a(0, i),
                          a(1, i), a(2, i));
    }
  }
  const auto cut = dir.write("cut.csv", text);
  const auto fifo = make_fifo(dir), cal = dir.file("live.json");
  std::string out;
  const int status = run(fmt::format("(cat {} > {} 2>/dev/null &); {} live --sensor accel --input {} "
                                     "--until-determined -o {}",
                                     cut, fifo, kTriax, fifo, cal),
                         &out);
  EXPECT_EQ(status, 3) << "written, but not determined: " << out;
  EXPECT_NE(out.find("not determined: no still pose with -z pointing up"), std::string::npos) << out;
  EXPECT_NE(out.find("still missing: rest it still with -z pointing up"), std::string::npos) << out;
  EXPECT_TRUE(io::read_calibration(cal)) << "the best fit so far is written";
}

TEST(LiveCli, AccelBadInputIsRefused) {
  TempDir dir;
  std::string out;
  std::string rows = "ax,ay,az\n";
  for (int i = 0; i < 50; ++i) rows += "0.01,0.02,1.0\n";
  const auto no_time = dir.write("no_time.csv", rows);
  EXPECT_EQ(run(fmt::format("{} live --sensor accel -o {} < {}", kTriax, dir.file("c.json"), no_time), &out), 2);
  EXPECT_NE(out.find("standard input: the rows have no time column (ax, ay, az), and the still poses need the sample "
                     "rate: give --rate HZ"),
            std::string::npos)
      << out;
  EXPECT_EQ(run(fmt::format("{} live --sensor accel --field 50 -o {} < {}", kTriax, dir.file("c.json"), no_time), &out),
            2);
  EXPECT_NE(out.find("--field applies to live --sensor mag"), std::string::npos) << out;
  EXPECT_EQ(run(fmt::format("{} live --gravity 9.81 -o {} < {}", kTriax, dir.file("c.json"), no_time), &out), 2);
  EXPECT_NE(out.find("--gravity applies to live --sensor accel or imu"), std::string::npos) << out;
  EXPECT_EQ(
      run(fmt::format("{} live --sensor accel --max-rate-error 0.01 -o {} < {}", kTriax, dir.file("c.json"), no_time),
          &out),
      2);
  EXPECT_NE(out.find("--max-rate-error applies to live --sensor imu"), std::string::npos) << out;
  // A clock that goes back (a board restarted) passes its rows over, counted.
  const auto back = dir.write("back.csv", "t,ax,ay,az\n0.00,0,0,1\n0.01,0,0,1\n0.005,0,0,1\n0.02,0,0,1\n");
  EXPECT_EQ(run(fmt::format("{} live --sensor accel -o {} < {}", kTriax, dir.file("c.json"), back), &out), 2);
  EXPECT_NE(out.find("3 samples, 1 line passed over (the last: line 4: found time 0.005 in column 1, expected one "
                     "after the last row's (0.01"),
            std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.json")));
}

// The IMU's: the scenario (30 s rest, 36 poses joined by turns) streamed at 4000 rows
// a second stops once the accelerometer and the gyroscope are determined, before the
// recording ends, with calibrate imu's CAL.json on the rows it saved.
TEST(LiveCli, ImuStopsOnceDeterminedWithCalibrateImusResult) {
  TempDir dir;
  const auto rec = dir.file("imu.csv");
  ASSERT_EQ(run(fmt::format("{} simulate imu --seed 3 --sensors accel,gyro -o {}", kTriax, rec)), 0);
  const auto cal = dir.file("live.json"), saved = dir.file("saved.csv");
  const std::string out = live_until_determined(dir, "imu", rec, 4000, cal, saved);
  EXPECT_NE(out.find(", gyroscope rate error "), std::string::npos) << out;
  EXPECT_EQ(test::read_text(saved).substr(0, 20), "t,ax,ay,az,gx,gy,gz\n");
}

}  // namespace
}  // namespace triax
