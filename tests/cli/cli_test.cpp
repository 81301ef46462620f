// End to end through the built binary: simulate -> calibrate -> evaluate -> apply.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_helpers.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/npy.hpp"
#include "triax/io/recording.hpp"
#include "triax/io/recording_writer.hpp"
#include "triax/quality/gravity_field_angle.hpp"

namespace triax {
namespace {

using test::run;
using test::TempDir;

using test::kTriax;

// The data a report page carries, as the page's script reads it.
nlohmann::json report_data(const std::string& html) {
  const std::string page = test::read_text(html), open = "<script id=\"triax-data\" type=\"application/json\">";
  const std::size_t begin = page.find(open) + open.size();
  const std::string escaped = page.substr(begin, page.find("</script>", begin) - begin);
  // The page writes "</" as "<\/" inside the script.
  std::string text;
  for (std::size_t i = 0; i < escaped.size(); ++i) {
    if (escaped.compare(i, 3, "<\\/") == 0) {
      text += "</";
      i += 2;
    } else {
      text += escaped[i];
    }
  }
  return nlohmann::json::parse(text);
}

// The library's errors name its options (LoadOptions::columns = ax=99); the command line
// says each as the flag that sets it, and never in the library's words.
TEST(Cli, LibraryErrorsAreSaidWithTheFlags) {
  TempDir dir;
  const auto rec = dir.file("six.csv"), cal = dir.file("cal.json");
  std::string out;
  ASSERT_EQ(run(kTriax + " simulate six-position --seed 4 -o " + rec, &out), 0) << out;
  ASSERT_EQ(run(kTriax + " calibrate accel " + rec + " -o " + cal, &out), 0) << out;
  const std::pair<std::string, std::string> cases[] = {
      {" calibrate accel " + rec + " --columns ax=99,ay=3,az=4 -o " + dir.file("x.json"),
       "triax: error: --columns ax=99: the file has columns 1..10"},
      {" calibrate accel " + rec + " --columns ax=2,ay=2,az=4 -o " + dir.file("x.json"),
       "triax: error: --columns: ax and ay are both column 2: each axis needs its own"},
      {" export ardupilot " + cal,
       "the accelerometer's raw unit is not known (the calibration does not record it): give --accel-raw-unit "
       "(m/s^2, g, mg)"},
      {" export ardupilot " + cal + " --instance 3 --accel-raw-unit g",
       "triax: error: --instance 3: ArduPilot has sensor slots 0, 1 and 2"},
      {" static " + rec + " --skip-lines 100000", "lines, all skipped by --skip-lines 100000"},
      {" static " + rec + " --min-static 0", "triax: error: --min-static 0 s: expected > 0"},
  };
  for (const auto& [args, said] : cases) {
    EXPECT_EQ(run(kTriax + args, &out), 2) << args << "\n" << out;
    EXPECT_NE(out.find(said), std::string::npos) << args << "\n" << out;
    EXPECT_EQ(out.find("Options::"), std::string::npos) << args << "\n" << out;
  }
}

TEST(Cli, SimulateCalibrateEvaluateApply) {
  TempDir dir;
  const auto rec = dir.file("six.csv"), truth = dir.file("truth.json"), cal = dir.file("cal.json");
  std::string out;
  ASSERT_EQ(run(kTriax + " simulate six-position --seed 4 -o " + rec + " --truth " + truth, &out), 0) << out;
  ASSERT_EQ(run(kTriax + " calibrate accel " + rec + " -o " + cal, &out), 0) << out;
  EXPECT_NE(out.find("method six-position"), std::string::npos) << out;
  ASSERT_EQ(run(kTriax + " calibrate gyro " + rec + " -o " + cal + " --update", &out), 0) << out;
  auto file = io::read_calibration(cal);
  ASSERT_TRUE(file) << file.error().message;
  ASSERT_TRUE((*file)[Sensor::accelerometer]);
  ASSERT_TRUE((*file)[Sensor::gyroscope]) << "--update merged";
  auto t = io::read_calibration(truth);
  ASSERT_TRUE(t);
  // Through the CSV (shortest exact numbers) the result is the in-memory one.
  EXPECT_LT(((*file)[Sensor::accelerometer]->A - (*t)[Sensor::accelerometer]->A).cwiseAbs().maxCoeff(), 1e-3);

  ASSERT_EQ(run(kTriax + " evaluate " + rec + " " + cal + " --json", &out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_LT(j["accelerometer"]["after"]["overall_rms"].get<double>(), 0.004);
  EXPECT_GT(j["accelerometer"]["before"]["overall_rms"].get<double>(), 0.01);

  const auto applied = dir.file("applied.csv");
  ASSERT_EQ(run(kTriax + " apply " + cal + " " + rec + " -o " + applied, &out), 0) << out;
  // Same header and row count; the calibrated file evaluates as calibrated already.
  const std::string original = test::read_text(rec), calibrated = test::read_text(applied);
  EXPECT_EQ(std::count(original.begin(), original.end(), '\n'), std::count(calibrated.begin(), calibrated.end(), '\n'));
  EXPECT_EQ(original.substr(0, original.find('\n')), calibrated.substr(0, calibrated.find('\n')));
}

TEST(Cli, MagnetometerFromAHeaderlessFile) {
  TempDir dir;
  const auto rec = dir.file("tumble.csv");
  std::string out;
  ASSERT_EQ(run(kTriax + " simulate tumble --worst-case --sensors mag -o " + rec), 0);
  // Strip the header and the time: a plain "x y z" file as many tools write.
  std::string text = test::read_text(rec), plain;
  std::size_t pos = text.find('\n') + 1;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    std::string line = text.substr(pos, end - pos);
    line = line.substr(line.find(',') + 1);
    std::replace(line.begin(), line.end(), ',', ' ');
    plain += line + "\n";
    pos = end + 1;
  }
  const auto xyz = dir.write("mag.txt", plain);
  ASSERT_EQ(run(kTriax + " calibrate mag " + xyz + " -o " + dir.file("cal.json"), &out), 0) << out;
  EXPECT_NE(out.find("method ml"), std::string::npos) << out;
  ASSERT_EQ(run(kTriax + " compare " + xyz + " --sensor mag", &out), 0) << out;
  EXPECT_NE(out.find("without mean removal"), std::string::npos) << out;
}

TEST(Cli, BadInputExitsTwoWithFileLineColumnAndKeepsOutputs) {
  TempDir dir;
  const auto bad = dir.write("bad.csv", "t,ax,ay,az\n0,1,2,3\n0.01,1,2\n");
  const auto cal = dir.write("cal.json", "keep me\n");
  std::string out;
  EXPECT_EQ(run(kTriax + " calibrate accel " + bad + " -o " + cal, &out), 2);
  EXPECT_NE(out.find(bad + ":3:9: found 3 fields, expected 4"), std::string::npos) << out;
  EXPECT_EQ(test::read_text(cal), "keep me\n");
  EXPECT_EQ(run(kTriax + " calibrate accel /nonexistent.csv -o " + cal, &out), 2);
  EXPECT_NE(out.find("cannot open"), std::string::npos);
  EXPECT_EQ(run(kTriax + " calibrate wheel " + bad, &out), 2);
  EXPECT_EQ(run(kTriax + " frobnicate", &out), 2);
  EXPECT_EQ(run(kTriax + " calibrate accel " + bad + " --method li --gravity -1", &out), 2);
}

// A text file read through its mapping that shrinks meanwhile raises SIGBUS at the first
// byte it lost: the command line says so and exits as for bad input, not with a crash. The
// signal is sent while triax waits at a FIFO it opened (live reads one: so after main
// installed its handler).
TEST(Cli, AFileThatShrinksWhileReadIsAnErrorNotACrash) {
  TempDir dir;
  const std::string fifo = dir.file("input.csv");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  int err[2];
  ASSERT_EQ(::pipe(err), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(err[1], STDERR_FILENO);
    ::close(err[0]);
    const std::string out = dir.file("out.json");
    ::execl(kTriax.c_str(), kTriax.c_str(), "live", "--input", fifo.c_str(), "-o", out.c_str(), "--quiet",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(err[1]);
  // A writer opens without waiting once triax holds the FIFO open for reading.
  int writer = -1;
  for (int k = 0; k < 60000 && writer < 0; ++k) {
    writer = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (writer < 0) ::usleep(500);
  }
  ASSERT_GE(writer, 0) << "triax never opened the FIFO";
  ::kill(pid, SIGBUS);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(writer);
  std::string said;
  char buffer[512];
  for (ssize_t n; (n = ::read(err[0], buffer, sizeof buffer)) > 0;) said.append(buffer, static_cast<std::size_t>(n));
  ::close(err[0]);
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(said.find("triax: error: "), std::string::npos) << said;
  EXPECT_NE(said.find("shrank while it was read"), std::string::npos) << said;
}

TEST(Cli, DegenerateDataIsExplainedNotFitted) {
  TempDir dir;
  // A yaw-only magnetometer turn: a circle.
  std::string text = "mx,my,mz\n";
  for (int i = 0; i < 400; ++i) {
    const double a = 6.283185307 * i / 400;
    text += std::to_string(30 * std::cos(a) + 5) + "," + std::to_string(30 * std::sin(a)) + ",-40\n";
  }
  const auto yaw = dir.write("yaw.csv", text);
  std::string out;
  EXPECT_EQ(run(kTriax + " calibrate mag " + yaw + " -o " + dir.file("c.json"), &out), 2);
  EXPECT_NE(out.find("plane"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.json")));
}

TEST(Cli, DemoRunsAndPrintsBothTables) {
  std::string out;
  ASSERT_EQ(run(kTriax + " demo", &out), 0) << out;
  EXPECT_NE(out.find("Table 1"), std::string::npos);
  EXPECT_NE(out.find("Table 2"), std::string::npos);
  EXPECT_NE(out.find("no conv."), std::string::npos);
}

TEST(Cli, StaticListsIntervals) {
  TempDir dir;
  const auto rec = dir.file("m.csv");
  ASSERT_EQ(run(kTriax + " simulate multi-position --poses 10 -o " + rec), 0);
  std::string out;
  ASSERT_EQ(run(kTriax + " static " + rec + " --json", &out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["intervals"].size(), 10u);
  EXPECT_TRUE(j["intervals"][0]["mean"].contains("accelerometer"));
}

}  // namespace
}  // namespace triax

namespace triax {
namespace {

// Ferraris' protocol end to end: the revolutions found, the full A within its errors of the
// truth; the same file from imucal's section list; the flags that need --turn-angle refused.
TEST(Cli, GyroscopeFromRevolutionsOfAKnownAngle) {
  TempDir dir;
  const auto rec = dir.file("ferraris.csv"), truth = dir.file("truth.json"), cal = dir.file("cal.json");
  std::string out;
  ASSERT_EQ(run(kTriax + " simulate ferraris --seed 7 --end-error 1 -o " + rec + " --truth " + truth, &out), 0) << out;
  ASSERT_EQ(run(kTriax + " calibrate gyro " + rec + " --turn-angle 360 -o " + cal, &out), 0) << out;
  EXPECT_NE(out.find("3 turns of 360 deg found"), std::string::npos) << out;
  const auto t = nlohmann::json::parse(test::read_text(truth))["gyroscope"];
  const auto c = nlohmann::json::parse(test::read_text(cal))["gyroscope"];
  EXPECT_EQ(c["method"], "known-turns");
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(c["A"][i][j].get<double>(), t["A"][i][j].get<double>(), 5 * c["A_std"][i][j].get<double>());
    }
  }
  // The same turns from a section list, rows of the simulated protocol at 100 Hz: 30 s on
  // x_p, four steps of 2 s with 3 s pauses, 2 s to the next face and 3 s on it, ...
  const auto sections = dir.file("sections.json");
  {
    std::ofstream s(sections);
    s << R"({"x_p": {"start": 100, "end": 2990}, "x_rot": {"start": 2995, "end": 5000}, )"
      << R"("x_a": {"start": 5220, "end": 5480}, "y_p": {"start": 5720, "end": 5980}, )"
      << R"("y_rot": {"start": 5995, "end": 8000}, "y_a": {"start": 8220, "end": 8480}, )"
      << R"("z_p": {"start": 8720, "end": 8980}, "z_rot": {"start": 8995, "end": 11000}, )"
      << R"("z_a": {"start": 11220, "end": 11480}})";
  }
  ASSERT_EQ(run(kTriax + " calibrate gyro " + rec + " --turn-angle 360 --sections " + sections + " -o " + cal, &out), 0)
      << out;
  EXPECT_NE(out.find("noise level from the sections"), std::string::npos) << out;
  const auto s = nlohmann::json::parse(test::read_text(cal))["gyroscope"];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(s["A"][i][j].get<double>(), t["A"][i][j].get<double>(), 5 * s["A_std"][i][j].get<double>());
    }
  }
  // The report of that calibration says where its A came from.
  const auto html = dir.file("report.html");
  ASSERT_EQ(run(kTriax + " report " + rec + " " + cal + " -o " + html, &out), 0) << out;
  bool named = false;
  const auto page = report_data(html);
  for (const auto& item : page["summary"]) {
    if (item["sensor"] != "gyroscope") continue;
    for (const auto& why : item["reasons"])
      named = named || why.get<std::string>().find("3 turns of 360 deg") != std::string::npos;
  }
  EXPECT_TRUE(named) << page["summary"].dump();
  // Turns of both kinds: calibrate imu takes the revolutions beside the pose turns.
  const auto both = dir.file("both.csv");
  ASSERT_EQ(run(kTriax + " simulate ferraris --poses 24 --seed 7 --end-error 1 -o " + both, &out), 0) << out;
  ASSERT_EQ(run(kTriax + " calibrate imu " + both + " --turn-angle 360 -o " + dir.file("imu.json"), &out), 0) << out;
  EXPECT_NE(out.find("and 3 revolutions of a known angle"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate imu " + both + " --turn-angle 360 --turn-axes ideal -o " + cal, &out), 2);
  EXPECT_NE(out.find("--turn-axes applies to calibrate gyro --turn-angle"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate accel " + rec + " --turn-angle 360 -o " + cal, &out), 2);
  EXPECT_NE(out.find("--turn-angle applies to calibrate gyro"), std::string::npos) << out;
  // A flag of another sensor is refused, naming where it belongs, not ignored.
  for (const auto& [command, message] : std::vector<std::pair<std::string, std::string>>{
           {"calibrate gyro " + rec + " --field 48", "--field applies to calibrate mag or imu"},
           {"calibrate accel " + rec + " --model hard", "--model applies to calibrate mag or imu"},
           {"calibrate mag " + rec + " --init-static 5", "--init-static applies to calibrate imu"},
           {"calibrate thermal " + rec + " --gravity 9.8", "--gravity applies to calibrate accel or imu"},
           {"calibrate imu " + rec + " --method li", "--method applies to calibrate accel, gyro or mag"},
           {"calibrate accel " + rec + " --turn-axes ideal", "--turn-axes applies to calibrate gyro --turn-angle"}}) {
    EXPECT_EQ(run(kTriax + " " + command + " -o " + cal, &out), 2) << command;
    EXPECT_NE(out.find(message), std::string::npos) << command << ": " << out;
  }
  EXPECT_EQ(run(kTriax + " calibrate gyro " + rec + " --sections " + sections + " -o " + cal, &out), 2);
  EXPECT_NE(out.find("name the turns of calibrate gyro --turn-angle"), std::string::npos) << out;
}

TEST(Cli, AllanOfASimulatedStillRecordingWithKalibrOutput) {
  TempDir dir;
  const auto gyro = dir.file("gyro.npy"), acc = dir.file("acc.csv"), truth = dir.file("noise.json");
  std::string out;
  ASSERT_EQ(
      run(kTriax + " simulate noise --white 0.002 --rrw 2e-4 --duration 1800 --seed 5 -o " + gyro + " --truth " + truth,
          &out),
      0)
      << out;
  ASSERT_EQ(run(kTriax + " allan " + gyro + " --sensor gyro -o " + dir.file("allan.json"), &out), 0) << out;
  const auto j = nlohmann::json::parse(test::read_text(dir.file("allan.json")));
  const auto& g = j["gyroscope"];
  ASSERT_EQ(g["tau"].size(), g["adev"]["x"].size());
  EXPECT_NEAR(g["tau"][0].get<double>(), 0.01, 1e-9);
  for (const char* axis : {"x", "y", "z"}) {
    const auto& n = g["parameters"][axis]["random_walk"];
    EXPECT_TRUE(n["present"].get<bool>());
    EXPECT_LE(n["ci95"][0].get<double>(), 0.002);
    EXPECT_GE(n["ci95"][1].get<double>(), 0.002);
  }
  // Kalibr needs both sensors; from one file with both, in SI units.
  ASSERT_EQ(run(kTriax + " simulate noise --white 0.003 --duration 600 --sensors accel -o " + acc, &out), 0) << out;
  EXPECT_EQ(run(kTriax + " allan " + acc + " --sensor accel --kalibr " + dir.file("imu.yaml"), &out), 2);
  EXPECT_NE(out.find("--kalibr needs both sensors"), std::string::npos) << out;
  // A time range of a text recording: [100 s, 400 s) at 100 Hz.
  ASSERT_EQ(run(kTriax + " allan " + acc + " --sensor accel --start 100 --end 400 -o " + dir.file("part.json"), &out),
            0)
      << out;
  const auto part = nlohmann::json::parse(test::read_text(dir.file("part.json")));
  EXPECT_EQ(part["accelerometer"]["samples"].get<int>(), 30000);

  // Both sensors in one file: Kalibr's imu.yaml with the white densities near the truth.
  const auto gyro_csv = dir.file("g.csv");
  ASSERT_EQ(run(kTriax + " simulate noise --white 0.002 --duration 600 --seed 2 -o " + gyro_csv, &out), 0) << out;
  std::istringstream gyro_lines(test::read_text(gyro_csv)), acc_lines(test::read_text(acc));
  std::string both, gl, al;
  while (std::getline(gyro_lines, gl) && std::getline(acc_lines, al)) both += gl + al.substr(al.find(',')) + "\n";
  const auto imu = dir.write("imu.csv", both);
  ASSERT_EQ(run(kTriax + " allan " + imu + " --sensor gyro,accel -o " + dir.file("both.json") + " --kalibr " +
                    dir.file("imu.yaml"),
                &out),
            0)
      << out;
  const std::string yaml = test::read_text(dir.file("imu.yaml"));
  auto value = [&](const std::string& key) {
    return std::stod(yaml.substr(yaml.find("\n" + key + ": ") + key.size() + 3));
  };
  EXPECT_NEAR(value("gyroscope_noise_density") / 0.002, 1.0, 0.05);
  EXPECT_NEAR(value("accelerometer_noise_density") / 0.003, 1.0, 0.05);
  EXPECT_NE(yaml.find("update_rate: 100"), std::string::npos) << yaml;
  // The choice behind each value is written beside it.
  EXPECT_NE(yaml.find("# gyroscope_noise_density: axis "), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("IEEE 952 fit read at tau"), std::string::npos) << yaml;

  // The conventional readings beside the fit, and the fit's check.
  for (const char* axis : {"x", "y", "z"}) {
    const auto& p = g["parameters"][axis];
    EXPECT_NEAR(p["conventional"]["white_noise"].get<double>() / 0.002, 1.0, 0.05) << axis;
    EXPECT_TRUE(p["conventional"]["bias_instability"].is_number());
    EXPECT_EQ(p["filter"]["points_left_out"].get<int>(), 0) << "no filter simulated";
    EXPECT_TRUE(p["goodness_of_fit"]["p_value"].is_number());
  }
  // allantools' octave spacing.
  ASSERT_EQ(run(kTriax + " allan " + gyro + " --taus octave -o " + dir.file("octave.json"), &out), 0) << out;
  const auto octave = nlohmann::json::parse(test::read_text(dir.file("octave.json")));
  EXPECT_EQ(octave["gyroscope"]["m"][0].get<int>(), 1);
  EXPECT_EQ(octave["gyroscope"]["m"][3].get<int>(), 8);
  EXPECT_EQ(run(kTriax + " allan " + gyro + " --taus fortnightly", &out), 2);
  EXPECT_NE(out.find("--taus fortnightly"), std::string::npos) << out;

  // A sensor that filters its output: the bend is found, named, and kept out of N.
  const auto filtered = dir.file("filtered.npy");
  ASSERT_EQ(
      run(kTriax + " simulate noise --white 0.002 --duration 3600 --seed 6 --filter lowpass:10 -o " + filtered, &out),
      0)
      << out;
  ASSERT_EQ(run(kTriax + " allan " + filtered + " -o " + dir.file("filtered.json"), &out), 0) << out;
  EXPECT_NE(out.find("the sensor's own filter bends the curve"), std::string::npos) << out;
  const auto bent = nlohmann::json::parse(test::read_text(dir.file("filtered.json")));
  for (const char* axis : {"x", "y", "z"}) {
    const auto& p = bent["gyroscope"]["parameters"][axis];
    EXPECT_GT(p["filter"]["points_left_out"].get<int>(), 0) << axis;
    EXPECT_NEAR(p["random_walk"]["value"].get<double>() / 0.002, 1.0, 0.05) << axis;
  }
  EXPECT_EQ(run(kTriax + " simulate noise --white 0.002 --filter lowpass:80 -o " + dir.file("bad.npy"), &out), 2);
  EXPECT_NE(out.find("rate / 2"), std::string::npos) << out;
}

}  // namespace
}  // namespace triax

namespace triax {
namespace {

// The geometric refinement from the CLI: same ellipsoid as li on full coverage, A
// upper-triangular, standard errors written.
TEST(Cli, MagnetometerMethodMl) {
  TempDir dir;
  const auto rec = dir.file("t.csv"), cal = dir.file("c.json"), truth = dir.file("truth.json");
  std::string out;
  ASSERT_EQ(run(kTriax + " simulate tumble --worst-case --seed 6 --sensors mag -o " + rec + " --truth " + truth), 0);
  ASSERT_EQ(run(kTriax + " calibrate mag " + rec + " --method ml --field 47.95 -o " + cal, &out), 0) << out;
  auto c = io::read_calibration(cal);
  ASSERT_TRUE(c) << c.error().message;
  const Calibration& m = *(*c)[Sensor::magnetometer];
  EXPECT_EQ(m.method, "ml");
  ASSERT_TRUE(m.b_std && m.A_std);
  EXPECT_EQ(m.A(1, 0), 0.0);
  const auto truth_file = io::read_calibration(truth);
  ASSERT_TRUE(truth_file);
  const Calibration& t = *(*truth_file)[Sensor::magnetometer];
  // Within 6 reported standard errors of the true centre on every axis.
  EXPECT_LT(((m.b - t.b).array() / m.b_std->array()).abs().maxCoeff(), 6.0) << (m.b - t.b).transpose();
}

// The trusted default on a recording with 2 % wild samples: the centre as accurate as
// on the clean file (within 1.5x of its error, or of 3 of its standard errors when the
// clean fit is lucky), the bad samples counted, the quality written to CAL.json.
TEST(Cli, MagnetometerDefaultShrugsOffOutliers) {
  TempDir dir;
  const auto rec = dir.file("t.csv"), truth = dir.file("truth.json");
  ASSERT_EQ(run(kTriax + " simulate tumble --seed 8 --sensors mag -o " + rec + " --truth " + truth), 0);
  const std::string text = test::read_text(rec);
  // Every 50th data row gets a 40 uT kick in x.
  std::istringstream in(text);
  std::string line, dirty;
  std::getline(in, line);
  dirty += line + "\n";
  for (int row = 0; std::getline(in, line); ++row) {
    if (row % 50 == 0) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
      f[f.size() - 3] = std::to_string(std::stod(f[f.size() - 3]) + 40.0);
      line.clear();
      for (std::size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + f[k];
    }
    dirty += line + "\n";
  }
  const auto bad = dir.write("dirty.csv", dirty);
  std::string out;
  ASSERT_EQ(run(kTriax + " calibrate mag " + rec + " --field 47.95 -o " + dir.file("clean.json"), &out), 0) << out;
  ASSERT_EQ(run(kTriax + " calibrate mag " + bad + " --field 47.95 -o " + dir.file("dirty.json"), &out), 0) << out;
  EXPECT_NE(out.find("down-weighted"), std::string::npos) << out;
  const Calibration t = *(*io::read_calibration(truth))[Sensor::magnetometer];
  const Calibration clean = *(*io::read_calibration(dir.file("clean.json")))[Sensor::magnetometer];
  const Calibration d = *(*io::read_calibration(dir.file("dirty.json")))[Sensor::magnetometer];
  ASSERT_TRUE(d.magnetometer_quality && clean.b_std);
  EXPECT_GE(d.magnetometer_quality->downweighted + d.magnetometer_quality->screened, 200u);
  EXPECT_EQ(d.method, "ml");
  const double clean_err = (clean.b - t.b).norm(), dirty_err = (d.b - t.b).norm();
  EXPECT_LT(dirty_err, std::max(1.5 * clean_err, 3 * clean.b_std->norm())) << dirty_err << " vs " << clean_err;
}

// .npy input, --model hard, --progress, and the refusals.
TEST(Cli, MagnetometerOptionsAndRefusals) {
  TempDir dir;
  const auto rec = dir.file("t.csv");
  ASSERT_EQ(run(kTriax + " simulate tumble --seed 2 --sensors mag --soft-iron 0 -o " + rec), 0);
  io::LoadOptions lo;
  lo.required = {Sensor::magnetometer};
  auto r = io::load_recording(rec, lo);
  ASSERT_TRUE(r) << r.error().message;
  const Eigen::Matrix3Xd& m = (*r)[Sensor::magnetometer];
  const auto npy = dir.file("mag.npy");
  ASSERT_TRUE(io::write_npy(npy, static_cast<std::size_t>(m.cols()), 3, [&](std::size_t i, double* out) {
    for (int k = 0; k < 3; ++k) out[k] = m(k, static_cast<Eigen::Index>(i));
  }));
  std::string out;
  ASSERT_EQ(run(kTriax + " calibrate mag " + npy + " --model hard --progress -o " + dir.file("h.json"), &out), 0)
      << out;
  EXPECT_NE(out.find("coverage"), std::string::npos) << out;
  EXPECT_NE(out.find("model hard"), std::string::npos) << out;
  const Calibration h = *(*io::read_calibration(dir.file("h.json")))[Sensor::magnetometer];
  ASSERT_TRUE(h.magnetometer_quality);
  EXPECT_EQ(h.magnetometer_quality->model, MagModel::hard);
  EXPECT_EQ(h.A(0, 1), 0.0);
  EXPECT_EQ(h.A(0, 0), h.A(1, 1));
  EXPECT_GT(h.magnetometer_quality->heading_error_deg, 0.0);

  // The same from text and from .npy.
  ASSERT_EQ(run(kTriax + " calibrate mag " + rec + " --model hard -o " + dir.file("t.json"), &out), 0) << out;
  const Calibration ht = *(*io::read_calibration(dir.file("t.json")))[Sensor::magnetometer];
  EXPECT_LT((ht.b - h.b).norm(), 1e-9);

  // A turn on a table (the six-position poses' first, held for long, is no cover).
  std::string flat = "mx,my,mz\n";
  for (int i = 0; i < 3000; ++i) {
    const double yaw = 2 * M_PI * i / 500.0;
    flat += fmt::format("{},{},{}\n", 22.5 * std::cos(yaw) + 10, 22.5 * std::sin(yaw) + 20, -42.3 + 0.01 * (i % 7));
  }
  const auto table = dir.write("flat.csv", flat);
  EXPECT_EQ(run(kTriax + " calibrate mag " + table + " -o " + dir.file("f.json"), &out), 2);
  EXPECT_NE(out.find("plane"), std::string::npos) << out;
  EXPECT_NE(out.find("none around +z"), std::string::npos) << out;  // the caps the turn never reached
  EXPECT_NE(out.find("around -z"), std::string::npos) << out;
  EXPECT_NE(out.find("--model planar"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("f.json")));
  // ... which the planar model calibrates: the horizontal field, its size estimated.
  ASSERT_EQ(run(kTriax + " calibrate mag " + table + " --model planar -o " + dir.file("f.json"), &out), 0) << out;
  EXPECT_NE(out.find("of the turn (36/36 sectors"), std::string::npos) << out;
  const Calibration flat_cal = *(*io::read_calibration(dir.file("f.json")))[Sensor::magnetometer];
  EXPECT_EQ(flat_cal.method, "planar");
  ASSERT_TRUE(flat_cal.magnetometer_quality && flat_cal.b_std);
  EXPECT_EQ(flat_cal.magnetometer_quality->model, MagModel::planar);
  EXPECT_NEAR(flat_cal.reference, 22.5, 1e-3);
  EXPECT_NEAR(flat_cal.b[0], 10, 1e-3);
  EXPECT_NEAR(flat_cal.b[1], 20, 1e-3);
  EXPECT_EQ(run(kTriax + " calibrate mag " + table + " --model planar --field 48 -o " + dir.file("g.json"), &out), 2);
  EXPECT_NE(out.find("drop --field"), std::string::npos) << out;
  // The report takes the same magnetometer flags.
  ASSERT_EQ(run(kTriax + " report " + table + " --model planar -o " + dir.file("f.html"), &out), 0) << out;
  EXPECT_NE(out.find("magnetometer: pass"), std::string::npos) << out;
  const auto flat_page = report_data(dir.file("f.html"));
  EXPECT_EQ(flat_page["sensors"]["magnetometer"]["calibration"]["method"], "planar");
  // Its coverage is the turn's: 36 sectors of heading, every sample in one of them.
  const auto& turn = flat_page["sensors"]["magnetometer"]["turn_coverage"]["counts"];
  ASSERT_EQ(turn.size(), 36u);
  std::size_t in_sectors = 0;
  for (const auto& n : turn) {
    EXPECT_GT(n.get<std::size_t>(), 0u);
    in_sectors += n.get<std::size_t>();
  }
  EXPECT_EQ(in_sectors, 3000u);
  EXPECT_FALSE(flat_page["sensors"]["magnetometer"].contains("coverage"));
  EXPECT_EQ(run(kTriax + " report " + table + " --model round -o " + dir.file("f.html"), &out), 2);

  EXPECT_EQ(run(kTriax + " calibrate mag " + rec + " --model round", &out), 2);
  EXPECT_NE(out.find("--model round"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate mag " + rec + " --field-unit uT --field-range 60,90 --strict-bounds", &out), 2);
  EXPECT_NE(out.find("outside 60..90"), std::string::npos) << out;
  // By default beyond the bounds is a warning, and the calibration is written.
  EXPECT_EQ(
      run(kTriax + " calibrate mag " + rec + " --field-unit uT --field-range 60,90 -o " + dir.file("w.json"), &out), 0)
      << out;
  EXPECT_NE(out.find("outside 60..90"), std::string::npos) << out;
  EXPECT_NE(test::read_text(dir.file("w.json")).find("outside 60..90"), std::string::npos);
}

// Where the file has an accelerometer beside the magnetometer, CAL.json's quality holds the
// independent check (the angle between gravity and the field), for the fit and for li.
TEST(Cli, MagnetometerCheckedAgainstGravity) {
  TempDir dir;
  std::string out;
  const std::string rec = TRIAX_TEST_DATA "/real/ck_explorer_acc_mag_log.csv";
  ASSERT_EQ(run(kTriax + " calibrate mag " + rec + " -o " + dir.file("c.json"), &out), 0) << out;
  EXPECT_NE(out.find("angle between gravity and the field"), std::string::npos) << out;
  const auto j = nlohmann::json::parse(test::read_text(dir.file("c.json")));
  const auto& a = j["magnetometer"]["quality"]["gravity_field_angle"];
  EXPECT_GT(a["samples"].get<int>(), 1000);
  EXPECT_NEAR(a["mean_deg"].get<double>(), 72.0, 2.0);
  EXPECT_GT(a["spread_li_deg"].get<double>(), 0.0);
  EXPECT_EQ(a["accelerometer"], "as recorded");
  const auto& q = j["magnetometer"]["quality"];
  EXPECT_EQ(q["jackknife_blocks"].get<int>(), 20);
  EXPECT_EQ(q["b_std_white"].size(), 3u);
  EXPECT_FALSE(q["uncertainty_reason"].get<std::string>().empty());
}

// The check keeps only the samples near the median norm of the first eighth of the file;
// where the rest moves differently (here the accelerometer reads 15 % more after it) those
// cannot decide the still samples, and the check reads the file again: the same figure as
// over the whole recording.
TEST(Cli, MagnetometerCheckReadsAgainWhereTheFirstRowsMisleadIt) {
  TempDir dir;
  const auto sim = dir.file("sim.csv");
  ASSERT_EQ(run(kTriax + " simulate tumble --seed 3 --duration 600 -o " + sim), 0);
  io::LoadOptions o;
  auto rec = io::load_recording(sim, o);
  ASSERT_TRUE(rec) << rec.error().message;
  Eigen::Matrix3Xd& acc = (*rec)[Sensor::accelerometer];
  acc.rightCols(acc.cols() - acc.cols() / 4) *= 1.15;
  const auto changed = dir.file("changed.csv");
  ASSERT_TRUE(io::write_recording_csv(changed, *rec));
  const auto whole = find_still_samples(acc);
  ASSERT_TRUE(whole);
  std::string out;
  ASSERT_EQ(run(kTriax + " calibrate mag " + changed + " -o " + dir.file("c.json"), &out), 0) << out;
  const auto j = nlohmann::json::parse(test::read_text(dir.file("c.json")));
  const auto& a = j["magnetometer"]["quality"]["gravity_field_angle"];
  EXPECT_EQ(a["samples"].get<std::size_t>(), whole->index.size());
}

// --field-from-wmm: the reference from the shipped World Magnetic Model, recorded in
// CAL.json; bad places and dates are errors.
TEST(Cli, FieldFromTheWorldMagneticModel) {
  TempDir dir;
  const auto rec = dir.file("t.csv");
  ASSERT_EQ(run(kTriax + " simulate tumble --seed 4 --sensors mag -o " + rec), 0);
  std::string out;
  ASSERT_EQ(
      run(kTriax + " calibrate mag " + rec + " --field-from-wmm 46.05 14.51 300 2026-12-13 -o " + dir.file("c.json"),
          &out),
      0)
      << out;
  const Calibration c = *(*io::read_calibration(dir.file("c.json")))[Sensor::magnetometer];
  // WMM2025 at Ljubljana: F = 48.44 uT (the test of the model itself is geo/wmm_test).
  EXPECT_NEAR(c.reference, 48.44, 0.01);
  EXPECT_EQ(c.unit, "uT");
  EXPECT_FALSE(c.reference_estimated);
  EXPECT_NE(c.options.at("field_source").find("inclination 62.7"), std::string::npos);
  EXPECT_EQ(run(kTriax + " calibrate mag " + rec + " --field-from-wmm 46 14.5 300 2031-01-01", &out), 2);
  EXPECT_NE(out.find("valid from"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate mag " + rec + " --field-from-wmm north 14.5 300 2026-01-01", &out), 2);
  EXPECT_NE(out.find("LAT"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate mag " + rec + " --field 48 --field-from-wmm 46 14.5 300 2026-01-01", &out), 2);
}

// calibrate imu: one file, or the sensors in separate files merged by time, give the same
// calibration; CAL.json holds all three sensors and how the recording was read.
TEST(Cli, CalibrateImuFromOneFileOrSeparateFiles) {
  TempDir dir;
  const auto rec = dir.file("imu.csv");
  ASSERT_EQ(run(kTriax + " simulate imu --seed 5 -o " + rec), 0);
  std::string out;
  ASSERT_EQ(run(kTriax + " calibrate imu " + rec + " -o " + dir.file("one.json"), &out), 0) << out;
  EXPECT_NE(out.find("still threshold"), std::string::npos) << out;
  EXPECT_NE(out.find("dip"), std::string::npos) << out;
  // The same columns split into three files, each with the time.
  std::istringstream in(test::read_text(rec));
  std::string line, acc, gyr, mag;
  std::getline(in, line);  // header: t,ax,ay,az,gx,gy,gz,mx,my,mz
  acc = "t,ax,ay,az\n", gyr = "t,gx,gy,gz\n", mag = "t,mx,my,mz\n";
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
    ASSERT_EQ(f.size(), 10u) << line;
    acc += f[0] + "," + f[1] + "," + f[2] + "," + f[3] + "\n";
    gyr += f[0] + "," + f[4] + "," + f[5] + "," + f[6] + "\n";
    mag += f[0] + "," + f[7] + "," + f[8] + "," + f[9] + "\n";
  }
  const auto a = dir.write("acc.csv", acc), g = dir.write("gyr.csv", gyr), m = dir.write("mag.csv", mag);
  ASSERT_EQ(
      run(kTriax + " calibrate imu --accel " + a + " --gyro " + g + " --mag " + m + " -o " + dir.file("three.json"),
          &out),
      0)
      << out;
  const auto one = io::read_calibration(dir.file("one.json")), three = io::read_calibration(dir.file("three.json"));
  ASSERT_TRUE(one && three);
  for (Sensor s : kAllSensors) {
    ASSERT_TRUE((*one)[s] && (*three)[s]) << to_string(s);
    EXPECT_LT(((*one)[s]->A - (*three)[s]->A).cwiseAbs().maxCoeff(), 1e-12) << to_string(s);
    EXPECT_LT(((*one)[s]->b - (*three)[s]->b).cwiseAbs().maxCoeff(), 1e-9) << to_string(s);
    EXPECT_TRUE((*one)[s]->A_std && (*one)[s]->b_std) << to_string(s);
  }
  // The report of the separate files calibrates them as `calibrate imu` does, its flags included.
  const auto html = dir.file("r.html");
  const std::string files = " --accel " + a + " --gyro " + g + " --mag " + m;
  ASSERT_EQ(run(kTriax + " report" + files + " --init-static 25 -o " + html, &out), 0) << out;
  EXPECT_NE(out.find("report of " + a + " + " + g), std::string::npos) << out;
  const auto page = report_data(html);
  ASSERT_TRUE(page.contains("imu")) << out;
  EXPECT_EQ(page["imu"]["initial_source"], "--init-static");
  EXPECT_NEAR(page["imu"]["initial"][1].get<double>(), 25.0, 0.02);
  ASSERT_EQ(run(kTriax + " calibrate imu" + files + " --init-static 25 -o " + dir.file("i25.json"), &out), 0) << out;
  const auto i25 = io::read_calibration(dir.file("i25.json"));
  ASSERT_TRUE(i25 && i25->imu);
  // The shaded intervals are the initial rest and the poses the calibration used.
  const auto& still = page["timeseries"]["still"];
  ASSERT_EQ(still.size(), i25->imu->poses_s.size() + 1);
  EXPECT_NEAR(still[0][1].get<double>(), 25.0, 0.02);
  for (std::size_t k = 0; k < i25->imu->poses_s.size(); ++k) {
    EXPECT_NEAR(still[k + 1][0].get<double>(), i25->imu->poses_s[k].first, 1e-6) << k;
    EXPECT_NEAR(still[k + 1][1].get<double>(), i25->imu->poses_s[k].second, 1e-6) << k;
  }
  for (Sensor s : kAllSensors) {
    const auto& A = page["sensors"][std::string(to_string(s))]["calibration"]["A"];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(A[r][c].get<double>(), (*i25)[s]->A(r, c)) << to_string(s);
    }
  }
  // A magnetometer at a fifth of the rate, beside one file of the other two: it keeps its
  // own samples, and the report draws it on the same clock.
  std::istringstream mag_lines(mag);
  std::string slow, one_file = "t,ax,ay,az,gx,gy,gz\n";
  for (int k = 0; std::getline(mag_lines, line); ++k) {
    if (k == 0 || k % 5 == 1) slow += line + "\n";
  }
  std::istringstream all_lines(test::read_text(rec));
  std::getline(all_lines, line);
  while (std::getline(all_lines, line)) {
    for (int cut = 0, commas = 0; cut < static_cast<int>(line.size()); ++cut) {
      if (line[static_cast<std::size_t>(cut)] == ',' && ++commas == 7) {
        one_file += line.substr(0, static_cast<std::size_t>(cut)) + "\n";
        break;
      }
    }
  }
  const auto m5 = dir.write("mag5.csv", slow), ag = dir.write("accgyr.csv", one_file);
  ASSERT_EQ(run(kTriax + " calibrate imu " + ag + " --mag " + m5 + " -o " + dir.file("m5.json"), &out), 0) << out;
  ASSERT_EQ(run(kTriax + " report " + ag + " --mag " + m5 + " -o " + html, &out), 0) << out;
  const auto slow_page = report_data(html);
  const auto& series = slow_page["timeseries"]["sensors"];
  EXPECT_NEAR(series["magnetometer"]["t"].back().get<double>(), series["accelerometer"]["t"].back().get<double>(), 0.1);
  const auto m5cal = io::read_calibration(dir.file("m5.json"));
  ASSERT_TRUE(m5cal && (*m5cal)[Sensor::magnetometer]);
  EXPECT_DOUBLE_EQ(slow_page["sensors"]["magnetometer"]["calibration"]["b"][0].get<double>(),
                   (*m5cal)[Sensor::magnetometer]->b[0]);
  EXPECT_NEAR((*m5cal)[Sensor::magnetometer]->b[0], (*one)[Sensor::magnetometer]->b[0],
              6 * (*one)[Sensor::magnetometer]->b_std->operator[](0) * std::sqrt(5.0));

  // ... or shows a given CAL.json of them.
  ASSERT_EQ(run(kTriax + " report --accel " + a + " --gyro " + g + " " + dir.file("one.json") + " -o " + html, &out), 0)
      << out;
  EXPECT_EQ(report_data(html)["sensors"]["gyroscope"]["calibration"]["A"][1][1].get<double>(),
            (*one)[Sensor::gyroscope]->A(1, 1));
  EXPECT_EQ(
      run(kTriax + " report --accel " + a + " --gyro " + g + " " + rec + " " + dir.file("one.json") + " -o " + html,
          &out),
      2);
  EXPECT_EQ(run(kTriax + " report -o " + html, &out), 2);
  EXPECT_NE(out.find("--accel ACC --gyro GYRO"), std::string::npos) << out;

  ASSERT_TRUE(one->imu);
  EXPECT_GE(one->imu->poses_s.size(), 36u);
  EXPECT_EQ(one->imu->sweep.size(), 10u);
  EXPECT_GT(one->imu->threshold_factor, 0.0);
  ASSERT_TRUE(one->imu->dip_deg);
  EXPECT_NEAR(*one->imu->dip_deg, 62.0, 0.1);

  // Too few poses: exit 2, saying how many were found and needed.
  ASSERT_EQ(run(kTriax + " simulate imu --seed 5 --poses 6 -o " + dir.file("few.csv")), 0);
  EXPECT_EQ(run(kTriax + " calibrate imu " + dir.file("few.csv") + " -o " + dir.file("few.json"), &out), 2);
  EXPECT_NE(out.find("found at most 6 still poses"), std::string::npos) << out;
  // Its report says so for every sensor and still draws the recording with the poses found.
  ASSERT_EQ(run(kTriax + " report --imu " + dir.file("few.csv") + " -o " + html, &out), 0) << out;
  EXPECT_NE(out.find("accelerometer: fail"), std::string::npos) << out;
  const auto failed = report_data(html);
  for (const auto& item : failed["summary"]) {
    EXPECT_EQ(item["status"], "fail") << item.dump();
    EXPECT_NE(item["reasons"][0].get<std::string>().find("found at most 6 still poses"), std::string::npos)
        << item.dump();
  }
  EXPECT_GE(failed["timeseries"]["still"].size(), 6u);
  EXPECT_TRUE(failed["sensors"]["magnetometer"].contains("cloud"));
  EXPECT_EQ(run(kTriax + " calibrate imu --accel " + a + " -o " + dir.file("x.json"), &out), 2);
  EXPECT_NE(out.find("--gyro"), std::string::npos) << out;
}

// triax report shows a given CAL.json's calibrations (the browser test checks the page
// itself), explains a sensor it cannot calibrate, and fails cleanly on bad input.
TEST(Cli, ReportUsesTheGivenCalibrationAndExplainsFailures) {
  TempDir dir;
  const auto rec = dir.file("multi.csv"), cal = dir.file("cal.json"), html = dir.file("r.html");
  ASSERT_EQ(run(kTriax + " simulate multi-position --seed 3 -o " + rec), 0);
  ASSERT_EQ(run(kTriax + " calibrate accel " + rec + " --method li -o " + cal), 0);
  std::string out;
  ASSERT_EQ(run(kTriax + " report " + rec + " " + cal + " -o " + html, &out), 0) << out;
  const std::string page = test::read_text(html);
  EXPECT_NE(page.find("\"method\":\"li\""), std::string::npos);
  EXPECT_NE(page.find("uPlot"), std::string::npos);
  EXPECT_EQ(page.find("<script src="), std::string::npos);    // nothing fetched at view time
  EXPECT_NE(page.find(" report " + rec), std::string::npos);  // the exact command
  // A tumble never holds still: the gyroscope's bias cannot be had, and the report says so.
  ASSERT_EQ(run(kTriax + " simulate tumble --seed 3 --duration 30 -o " + dir.file("t.csv")), 0);
  ASSERT_EQ(run(kTriax + " report " + dir.file("t.csv") + " -o " + html, &out), 0) << out;
  EXPECT_NE(out.find("gyroscope: fail"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " report " + dir.file("missing.csv") + " -o " + html, &out), 2);
  EXPECT_NE(out.find("missing.csv"), std::string::npos) << out;
}

TEST(Cli, ReportShowsEverySensorsTimeSeriesWithItsExtremes) {
  TempDir dir;
  const auto rec = dir.file("still.csv"), html = dir.file("r.html");
  // 20000 quiet samples and one spike on ax at a sample that a stride of 10 or 20 skips.
  const int n = 20000, spike = 12345;
  std::string text = "t,ax,ay,az,gx,gy,gz,mx,my,mz\n";
  for (int i = 0; i < n; ++i) {
    const double wobble = 1e-3 * (i % 7);
    text += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", i * 0.01, i == spike ? 777.77 : wobble, 0, 1, wobble, 0, 0,
                        20 + wobble, 0, -40);
  }
  { std::ofstream(rec) << text; }
  std::string out;
  ASSERT_EQ(run(kTriax + " report " + rec + " -o " + html + " --max-points 1000", &out), 0) << out;
  const auto ts = report_data(html)["timeseries"];
  ASSERT_TRUE(ts.contains("sensors")) << ts.dump().substr(0, 300);
  for (const char* name : {"accelerometer", "gyroscope", "magnetometer"}) {
    ASSERT_TRUE(ts["sensors"].contains(name)) << name;
    const auto& s = ts["sensors"][name];
    EXPECT_LE(s["t"].size(), 1000u) << name;
    EXPECT_GE(s["t"].size(), 1000u / 6) << name;  // a sample at least in each bucket of the envelope
    for (const auto& [axis, values] : s["series"].items()) EXPECT_EQ(values.size(), s["t"].size()) << name << axis;
  }
  const auto& ax = ts["sensors"]["accelerometer"]["series"]["ax"];
  EXPECT_EQ(*std::max_element(ax.begin(), ax.end()), 777.77) << "the spike was decimated away";
  const auto& t = ts["sensors"]["accelerometer"]["t"];
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
}

}  // namespace
}  // namespace triax
