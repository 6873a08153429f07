// Configuration loading (docs/config.md): defaults, presets, layering of files and --set overrides,
// the error messages for every kind of bad input, the to_toml round trip, and the shared app CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "agglo/base/errors.hpp"
#include "agglo/engine/contact_params.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/laws/elastic_material.hpp"
#include "agglo/setup/config.hpp"
#include "cli.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

const fs::path kPresets = fs::path(AGGLO_SOURCE_DIR) / "data" / "presets";

// A fresh folder per test for the TOML files it writes.
class ConfigFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("agglo-test-config-") + info->test_suite_name() + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  fs::path dir_;
};

// The message of the InputError that `f` throws; fails the test if it throws nothing or another
// type.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than InputError: " << e.what();
    return {};
  }
  ADD_FAILURE() << "did not throw";
  return {};
}

std::string parse_error(const std::string& text) {
  return input_error([&] { parse_config(text, "config.toml"); });
}

std::string set_error(const std::string& override_text) {
  return input_error([&] { load_config({}, {override_text}); });
}

Config with_set(const std::vector<std::string>& overrides) {
  return load_config({}, overrides);
}

// ------------------------------------------------------------------------------------------------
// Defaults and presets

TEST(ConfigDefaults, EqualTheHeader) {
  const Config c = load_config({}, {});
  EXPECT_EQ(c, Config{});
  EXPECT_EQ(parse_config("", "empty.toml"), Config{});
  // The header's values, written out once more here.
  EXPECT_EQ(c.particles.d_max, 10e-6);
  EXPECT_EQ(c.particles.size_ratio, 1.0);
  EXPECT_EQ(c.particles.density, 2600.0);
  EXPECT_EQ(c.contact.k_n, 1000.0);
  EXPECT_EQ(c.contact.k_t, 800.0);
  EXPECT_EQ(c.contact.gamma_n, 5e-5);
  EXPECT_EQ(c.contact.gamma_t, 5e-5);
  EXPECT_EQ(c.contact.friction, 0.4);
  EXPECT_EQ(c.contact.damping, "capped");  // Table 1's gamma wherever within critical
  EXPECT_EQ(c.law_parameters[kDampingRatio], 1.0);
  EXPECT_FALSE(c.capillary.kappa.has_value());
  EXPECT_EQ(c.capillary.surface_tension, 0.072);
  EXPECT_EQ(c.capillary.contact_angle, 0.0);
  EXPECT_EQ(c.law_parameters[kLambdaPrefactor], 0.9);
  EXPECT_EQ(c.liquid.volume_ratio, 0.018);
  EXPECT_EQ(c.liquid.mode, LiquidMode::uniform);
  EXPECT_EQ(c.liquid.update_every, 1);
  EXPECT_EQ(c.pack.particles, 26000);
  EXPECT_EQ(c.pack.friction, 0.0);
  EXPECT_EQ(c.pack.pressure, 1e4);
  EXPECT_EQ(c.pack.packing_fraction_start, 0.3);
  EXPECT_EQ(c.granule.particles, 5000);
  EXPECT_FALSE(c.compress.platen_speed.has_value());
  EXPECT_EQ(c.compress.inertial_number, 1e-3);
  EXPECT_EQ(c.compress.strain_max, 0.3);
  EXPECT_EQ(c.compress.relax_time, 2e-5);
  EXPECT_EQ(c.compress.output_every, 1000);
  EXPECT_EQ(c.compress.vtk_every, 0);
  EXPECT_FALSE(c.compress.wall_friction.has_value());
  EXPECT_FALSE(c.compress.wet_platens);
  EXPECT_FALSE(c.run.dt.has_value());
  EXPECT_EQ(c.run.dt_max, 1e-9);
  EXPECT_EQ(c.run.spring_safety, 0.1);
  EXPECT_EQ(c.run.seed, 1u);
  EXPECT_EQ(c.run.threads, 0);
  EXPECT_EQ(c.run.checkpoint_every, 100000);
  EXPECT_TRUE(c.study.friction.empty());
  EXPECT_TRUE(c.study.size_ratio.empty());
  EXPECT_EQ(c.study.samples, 1);
  EXPECT_EQ(c.study.jobs, 0);  // from the machine
  EXPECT_EQ(c.study.threads_per_job, 0);
  EXPECT_TRUE(c.study.variants.empty());
  EXPECT_TRUE(c.slurm.partition.empty());
  EXPECT_TRUE(c.slurm.extra.empty());
}

TEST(ConfigDefaults, KappaValue) {
  CapillaryConfig cap;
  EXPECT_NEAR(cap.kappa_value(), 0.4523893421169302, 1e-15);  // 2 pi 0.072
  cap.contact_angle = std::numbers::pi / 3;                   // cos = 1/2
  EXPECT_NEAR(cap.kappa_value(), 0.2261946710584651, 1e-15);
  cap.kappa = 0.45;
  EXPECT_EQ(cap.kappa_value(), 0.45);
}

TEST(ConfigDefaults, ModeNames) {
  // Checkpoints store a damping law's index: the list's order is fixed, new laws go at its end.
  EXPECT_EQ(law_names<DampingLaws>(),
            (std::vector<std::string>{"viscous", "ratio", "capped", "capped_per_mode"}));
  EXPECT_EQ(to_string(LiquidMode::uniform), "uniform");
  EXPECT_EQ(to_string(LiquidMode::local), "local");
}

TEST(ConfigPresets, EveryPresetLoads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kPresets)) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(load_config({entry.path().string()}, {}));
    ++count;
  }
  EXPECT_GE(count, 2);
}

TEST(ConfigPresets, PaperIsTable1) {
  const Config c = load_config({(kPresets / "paper.toml").string()}, {});
  EXPECT_EQ(c.particles.d_max, 10e-6);
  EXPECT_EQ(c.particles.density, 2600.0);
  EXPECT_EQ(c.contact.k_n, 1000.0);
  EXPECT_EQ(c.contact.k_t, 800.0);
  EXPECT_EQ(c.contact.gamma_n, 5e-5);
  EXPECT_EQ(c.contact.gamma_t, 5e-5);
  EXPECT_EQ(c.contact.friction, 0.4);
  EXPECT_EQ(c.contact.damping, "capped");
  EXPECT_EQ(c.law_parameters[kDampingRatio], 1.0);
  EXPECT_EQ(c.capillary.kappa, 0.45);
  EXPECT_EQ(c.capillary.surface_tension, 0.072);
  EXPECT_EQ(c.granule.particles, 5000);
  EXPECT_EQ(c.pack.particles, 26000);
  EXPECT_FALSE(c.run.dt.has_value());
  EXPECT_EQ(c.run.dt_max, 1e-9);
  const std::vector<double> mu = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  EXPECT_EQ(c.study.friction, mu);
  EXPECT_EQ(c.study.size_ratio, (std::vector<double>{1.0, 2.0, 5.0}));
  EXPECT_EQ(c.study.samples, 3);
}

TEST(ConfigPresets, QuickIsThePaperPhysicsOnASmallGrid) {
  const Config paper = load_config({(kPresets / "paper.toml").string()}, {});
  const Config quick = load_config({(kPresets / "quick.toml").string()}, {});
  EXPECT_EQ(quick.particles, paper.particles);
  EXPECT_EQ(quick.contact, paper.contact);
  EXPECT_EQ(quick.capillary, paper.capillary);
  EXPECT_EQ(quick.liquid, paper.liquid);
  EXPECT_EQ(quick.run, paper.run);
  EXPECT_EQ(quick.granule.particles, 800);
  EXPECT_EQ(quick.pack.particles, 7000);
  EXPECT_EQ(quick.study.friction, (std::vector<double>{0.0, 0.2, 0.4, 0.6, 1.0}));
  EXPECT_EQ(quick.study.size_ratio, (std::vector<double>{1.0, 2.0, 5.0}));
  EXPECT_EQ(quick.study.samples, 2);
}

// ------------------------------------------------------------------------------------------------
// Layering: files in order, then overrides

TEST_F(ConfigFiles, LaterFileWinsPerKey) {
  const auto a = write("a.toml", "[contact]\nk_n = 1500\nfriction = 0.2\n[run]\nseed = 7\n");
  const auto b = write("b.toml", "[contact]\nk_n = 2500.5\n");
  const Config c = load_config({a, b}, {});
  EXPECT_EQ(c.contact.k_n, 2500.5);
  EXPECT_EQ(c.contact.friction, 0.2);  // kept from a: merged per key, not per section
  EXPECT_EQ(c.run.seed, 7u);
  EXPECT_EQ(c.contact.k_t, 800.0);  // untouched default
  EXPECT_EQ(load_config({b, a}, {}).contact.k_n, 1500.0);
}

TEST_F(ConfigFiles, OverrideWinsOverFiles) {
  const auto a = write("a.toml", "[contact]\nk_n = 1500\n[liquid]\nmode = \"local\"\n");
  const Config c = load_config({a}, {"contact.k_n=3000", "liquid.mode=uniform"});
  EXPECT_EQ(c.contact.k_n, 3000.0);
  EXPECT_EQ(c.liquid.mode, LiquidMode::uniform);
  EXPECT_EQ(load_config({a}, {"contact.k_n=1", "contact.k_n=2"}).contact.k_n, 2.0);
}

TEST_F(ConfigFiles, PresetThenOverride) {
  const Config c = load_config({(kPresets / "paper.toml").string()},
                               {"contact.friction=0.7", "particles.size_ratio=2"});
  EXPECT_EQ(c.contact.friction, 0.7);
  EXPECT_EQ(c.particles.size_ratio, 2.0);
  EXPECT_EQ(c.capillary.kappa, 0.45);
}

TEST_F(ConfigFiles, MissingFileIsNamed) {
  const std::string path = (dir_ / "nope.toml").string();
  const std::string msg = input_error([&] { load_config({path}, {}); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  const std::string dir_msg = input_error([&] { load_config({dir_.string()}, {}); });
  EXPECT_NE(dir_msg.find(dir_.string()), std::string::npos) << dir_msg;
}

TEST_F(ConfigFiles, SyntaxErrorNamesFileAndLine) {
  const auto bad = write("bad.toml", "[contact]\nk_n = 1000\nk_t = = 3\n");
  const std::string msg = input_error([&] { load_config({bad}, {}); });
  EXPECT_NE(msg.find(bad + ":3:"), std::string::npos) << msg;
}

TEST_F(ConfigFiles, ErrorsInFilesNameFileAndLine) {
  const auto bad = write("bad.toml", "# comment\n[contact]\nk_n = 1000\nk_nn = 5\n");
  const std::string msg = input_error([&] { load_config({bad}, {}); });
  EXPECT_NE(msg.find(bad + ":4: unknown key 'contact.k_nn'"), std::string::npos) << msg;
  const auto neg = write("neg.toml", "[run]\nthreads = 2\n\n[contact]\nk_n = -5\n");
  const std::string neg_msg = input_error([&] { load_config({neg}, {}); });
  EXPECT_NE(neg_msg.find(neg + ":5: contact.k_n = -5: must be > 0 (N/m)"), std::string::npos)
      << neg_msg;
}

// ------------------------------------------------------------------------------------------------
// Error messages

TEST(ConfigErrors, UnknownKeyListsTheKnownOnes) {
  const std::string msg = parse_error("[contact]\nk_n = 1000\nk_nn = 5\n");
  EXPECT_NE(msg.find("config.toml:3: unknown key 'contact.k_nn' (known keys of [contact]: k_n, "
                     "k_t, gamma_n, gamma_t, friction, damping, damping_ratio, normal, tangential, "
                     "youngs_modulus, poisson_ratio)"),
            std::string::npos)
      << msg;
}

TEST(ConfigErrors, UnknownSection) {
  const std::string msg = parse_error("[particles]\nd_max = 1e-5\n[contacts]\nk_n = 5\n");
  EXPECT_NE(msg.find("config.toml:3: unknown section [contacts]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[contact]"), std::string::npos) << msg;  // lists the known ones
}

TEST(ConfigErrors, StructureProblems) {
  EXPECT_NE(parse_error("k_n = 5\n").find("config.toml:1: key 'k_n' is outside any section"),
            std::string::npos);
  EXPECT_NE(parse_error("contact = 5\n").find("'contact' must be a section"), std::string::npos);
  EXPECT_NE(parse_error("[contact.law]\nk = 1\n").find("unknown key 'contact.law'"),
            std::string::npos);
}

TEST(ConfigErrors, FirstProblemInTheFileIsReported) {
  // toml++ sorts keys by name; the error must still be the first one written.
  const std::string msg = parse_error("[contact]\nk_t = -1\nfriction = -1\n");
  EXPECT_NE(msg.find("config.toml:2: contact.k_t"), std::string::npos) << msg;
}

TEST(ConfigErrors, WrongType) {
  const std::string msg = parse_error("[contact]\nk_n = \"stiff\"\n");
  EXPECT_NE(msg.find("config.toml:2: contact.k_n = \"stiff\": expected a number, not a string"),
            std::string::npos)
      << msg;
  EXPECT_NE(parse_error("[compress]\nwet_platens = 1\n").find("expected true or false"),
            std::string::npos);
  EXPECT_NE(parse_error("[slurm]\npartition = 3\n").find("slurm.partition = 3: expected a string"),
            std::string::npos);
  EXPECT_NE(
      parse_error("[study]\nfriction = [0, \"x\"]\n").find("item 2 (\"x\"): expected a number"),
      std::string::npos);
  EXPECT_NE(parse_error("[contact]\nk_n = [1]\n").find("expected a number, not a list"),
            std::string::npos);
}

TEST(ConfigErrors, IntegerRule) {
  // An integer stands for a number; a float never stands for an integer.
  EXPECT_EQ(parse_config("[contact]\nk_n = 1500\n", "c").contact.k_n, 1500.0);
  const std::string msg = parse_error("[granule]\nparticles = 5000.0\n");
  EXPECT_NE(msg.find("granule.particles = 5000.0: expected an integer"), std::string::npos) << msg;
  EXPECT_NE(parse_error("[granule]\nparticles = 2.5\n").find("expected an integer"),
            std::string::npos);
  EXPECT_NE(parse_error("[granule]\nparticles = 3000000000\n").find("must be <= 2147483647"),
            std::string::npos);
}

TEST(ConfigErrors, NegativeStiffness) {
  const std::string msg = parse_error("[contact]\nk_n = -5\n");
  EXPECT_NE(msg.find("config.toml:2: contact.k_n = -5: must be > 0 (N/m)"), std::string::npos)
      << msg;
  EXPECT_NE(set_error("contact.k_t=0").find("--set contact.k_t=0: must be > 0 (N/m)"),
            std::string::npos);
}

TEST(ConfigErrors, NegativeFriction) {
  const std::string msg = parse_error("[contact]\nfriction = -0.1\n");
  EXPECT_NE(msg.find("contact.friction = -0.1: must be >= 0"), std::string::npos) << msg;
}

TEST(ConfigErrors, BadDampingLaw) {
  const std::string msg = parse_error("[contact]\ndamping = \"critical\"\n");
  EXPECT_NE(msg.find("contact.damping = \"critical\": must be one of \"viscous\", \"ratio\", "
                     "\"capped\""),
            std::string::npos)
      << msg;
  EXPECT_NE(set_error("liquid.mode=global").find("--set liquid.mode=global: must be one of"),
            std::string::npos);
}

TEST(ConfigErrors, BadBridgeLawOrViscosity) {
  const std::string msg = parse_error("[capillary]\nlaw = \"laplace\"\n");
  EXPECT_NE(msg.find("config.toml:2: capillary.law = \"laplace\": must be one of \"richefeu\", "
                     "\"willett\""),
            std::string::npos)
      << msg;
  EXPECT_EQ(load_config({}, {"capillary.law=willett"}).capillary.law, "willett");
  // Left out of the resolved configuration at its default (records written before it existed
  // still match), written when set.
  EXPECT_EQ(to_toml(Config{}).find("law ="), std::string::npos);
  Config willett;
  willett.capillary.law = "willett";
  EXPECT_NE(to_toml(willett).find("law = \"willett\""), std::string::npos);
  EXPECT_EQ(parse_config(to_toml(willett), "resolved"), willett);
  const std::string viscosity = parse_error("[capillary]\nviscosity = -1e-3\n");
  EXPECT_NE(viscosity.find("capillary.viscosity = -0.001: must be >= 0 (Pa s)"), std::string::npos)
      << viscosity;
  EXPECT_EQ(to_toml(Config{}).find("viscosity"), std::string::npos);
}

TEST(ConfigErrors, BadContactLawsOrElasticConstants) {
  const std::string normal = parse_error("[contact]\nnormal = \"hooke\"\n");
  EXPECT_NE(normal.find("config.toml:2: contact.normal = \"hooke\": must be one of \"linear\", "
                        "\"hertz\""),
            std::string::npos)
      << normal;
  EXPECT_NE(set_error("contact.tangential=cattaneo")
                .find("--set contact.tangential=cattaneo: must be one of \"linear\", \"mindlin\""),
            std::string::npos);
  EXPECT_NE(set_error("contact.poisson_ratio=0.5").find("must be in [0, 0.5)"), std::string::npos);
  EXPECT_NE(set_error("contact.youngs_modulus=0").find("must be > 0 (Pa)"), std::string::npos);
  const Config hertz = load_config(
      {}, {"contact.normal=hertz", "contact.tangential=mindlin", "contact.damping=viscous",
           "contact.youngs_modulus=1e9", "contact.poisson_ratio=0.3"});
  EXPECT_EQ(hertz.contact.normal, "hertz");
  EXPECT_EQ(hertz.contact.tangential, "mindlin");
  EXPECT_EQ(hertz.law_parameters[kYoungsModulus], 1e9);
  EXPECT_EQ(hertz.law_parameters[kPoissonRatio], 0.3);
  EXPECT_EQ(parse_config(to_toml(hertz), "resolved"), hertz);
  // Left out of the resolved configuration at their defaults: records written before the laws
  // existed still match.
  for (const char* key : {"normal =", "tangential =", "youngs_modulus", "poisson_ratio"})
    EXPECT_EQ(to_toml(Config{}).find(key), std::string::npos) << key;
  // zeta, a damping law's parameter, stays where the records have always had it, right after
  // contact.damping, also where contact.normal is written.
  EXPECT_NE(to_toml(load_config({}, {"contact.normal=hertz"}))
                .find("damping = \"capped\"\ndamping_ratio = 1.0\nnormal = \"hertz\"\n"),
            std::string::npos);
  // Every damping law goes with them (their stiffness at 1 % overlap stands for k_n and k_t).
  EXPECT_EQ(load_config({}, {"contact.normal=hertz", "contact.damping=capped"}).contact.damping,
            "capped");
  // A Config built in code is checked where the run takes it.
  Config bad;
  bad.contact.normal = "hooke";
  EXPECT_THROW(ContactParams{bad}, InputError);
}

TEST(ConfigErrors, BadDtString) {
  const std::string msg = parse_error("[run]\ndt = \"fast\"\n");
  EXPECT_NE(msg.find("config.toml:2: run.dt = \"fast\": expected a number > 0 (s) or \"auto\""),
            std::string::npos)
      << msg;
  EXPECT_NE(set_error("run.dt=-1e-9").find("--set run.dt=-1e-9: must be > 0 (s)"),
            std::string::npos);
  EXPECT_NE(parse_error("[run]\ndt = true\n").find("or \"auto\""), std::string::npos);
}

TEST(ConfigErrors, NonFiniteNumbers) {
  EXPECT_NE(parse_error("[contact]\nk_n = inf\n").find("must be a finite number"),
            std::string::npos);
  EXPECT_NE(set_error("contact.friction=nan").find("must be a finite number"), std::string::npos);
}

// Every range rule of config.hpp: a value just outside is refused with a message naming the key,
// a value at or just inside the boundary is accepted.
TEST(ConfigErrors, EveryRange) {
  struct Case {
    std::string key, bad, good, rule;
  };
  const std::vector<Case> cases = {
      {"particles.d_max", "0", "1e-6", "> 0"},
      {"particles.size_ratio", "0.99", "1", ">= 1"},
      {"particles.density", "0", "1000", "> 0"},
      {"contact.k_n", "0", "1", "> 0"},
      {"contact.k_t", "-1", "1", "> 0"},
      {"contact.gamma_n", "-1e-9", "0", ">= 0"},
      {"contact.gamma_t", "-1e-9", "0", ">= 0"},
      {"contact.friction", "-0.01", "0", ">= 0"},
      {"contact.damping_ratio", "0", "0.5", "> 0"},
      {"capillary.kappa", "-0.1", "0", ">= 0"},
      {"capillary.surface_tension", "-0.1", "0", ">= 0"},
      {"capillary.contact_angle", "-0.1", "0", "in [0, pi/2)"},
      {"capillary.contact_angle", "1.5707963267948966", "1.57", "in [0, pi/2)"},
      {"capillary.lambda_prefactor", "0", "0.5", "> 0"},
      {"liquid.volume_ratio", "-0.1", "0", ">= 0"},
      {"liquid.update_every", "0", "1", ">= 1"},
      {"pack.particles", "1", "2", ">= 2"},
      {"pack.friction", "-1", "0", ">= 0"},
      {"pack.pressure", "0", "1", "> 0"},
      {"pack.packing_fraction_start", "0", "0.5", "in (0, 0.5]"},
      {"pack.packing_fraction_start", "0.51", "0.01", "in (0, 0.5]"},
      {"granule.particles", "0", "1", ">= 1"},
      {"compress.platen_speed", "0", "0.01", "> 0"},
      {"compress.inertial_number", "0", "1e-4", "> 0"},
      {"compress.strain_max", "0", "0.5", "in (0, 1)"},
      {"compress.strain_max", "1", "0.99", "in (0, 1)"},
      {"compress.relax_time", "-1", "0", ">= 0"},
      {"compress.output_every", "0", "1", ">= 1"},
      {"compress.vtk_every", "-1", "0", ">= 0"},
      {"compress.wall_friction", "-1", "0", ">= 0"},
      {"run.dt", "0", "1e-10", "> 0"},
      {"run.dt_max", "0", "1e-10", "> 0"},
      {"run.spring_safety", "0", "0.05", "in (0, 0.5]"},
      {"run.spring_safety", "0.51", "0.5", "in (0, 0.5]"},
      {"run.seed", "-1", "0", ">= 0"},
      {"run.threads", "-1", "0", ">= 0"},
      {"run.checkpoint_every", "-1", "0", ">= 0"},
      {"study.friction", "[0, -0.1]", "[0, 1]", ">= 0"},
      {"study.size_ratio", "[1, 0.5]", "[1, 5]", ">= 1"},
      {"study.samples", "0", "1", ">= 1"},
      {"study.jobs", "-1", "1", ">= 0"},
      {"study.threads_per_job", "-1", "1", ">= 0"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.key + " = " + c.bad);
    const std::string msg = set_error(c.key + "=" + c.bad);
    EXPECT_NE(msg.find("--set " + c.key + "=" + c.bad), std::string::npos) << msg;
    EXPECT_NE(msg.find("must be " + c.rule), std::string::npos) << msg;
    EXPECT_NO_THROW(with_set({c.key + "=" + c.good}));
    // The same from a file: file, line, key and value in the message.
    const auto dot = c.key.find('.');
    const std::string toml =
        "\n[" + c.key.substr(0, dot) + "]\n" + c.key.substr(dot + 1) + " = " + c.bad + "\n";
    const std::string file_msg = parse_error(toml);
    EXPECT_NE(file_msg.find("config.toml:3: " + c.key + " = "), std::string::npos) << file_msg;
    EXPECT_NE(file_msg.find("must be " + c.rule), std::string::npos) << file_msg;
  }
}

// ------------------------------------------------------------------------------------------------
// --set parsing

TEST(ConfigOverride, Numbers) {
  const Config c = with_set({"run.dt=2e-10", "contact.k_n=1500", "contact.k_t=1_000.5",
                             "run.seed=42", "compress.platen_speed=0.05"});
  EXPECT_EQ(c.run.dt, 2e-10);
  EXPECT_EQ(c.contact.k_n, 1500.0);
  EXPECT_EQ(c.contact.k_t, 1000.5);
  EXPECT_EQ(c.run.seed, 42u);
  EXPECT_EQ(c.compress.platen_speed, 0.05);
  EXPECT_EQ(with_set({" contact.k_n = 7 "}).contact.k_n, 7.0);  // spaces around are trimmed
}

TEST(ConfigOverride, StringsAndBareWords) {
  EXPECT_EQ(with_set({"liquid.mode=\"local\""}).liquid.mode, LiquidMode::local);
  EXPECT_EQ(with_set({"liquid.mode=local"}).liquid.mode, LiquidMode::local);
  EXPECT_EQ(with_set({"contact.damping=ratio"}).contact.damping, "ratio");
  EXPECT_EQ(with_set({"slurm.partition=gpu-a100"}).slurm.partition, "gpu-a100");
  EXPECT_EQ(with_set({"slurm.account=1234"}).slurm.account, "1234");  // a number, kept as text
  EXPECT_EQ(with_set({"slurm.time_limit=01:00:00"}).slurm.time_limit, "01:00:00");  // a TOML time
  EXPECT_EQ(with_set({"slurm.partition="}).slurm.partition, "");
  EXPECT_TRUE(with_set({"compress.wet_platens=true"}).compress.wet_platens);
  EXPECT_FALSE(with_set({"compress.wet_platens=false"}).compress.wet_platens);
  EXPECT_NE(set_error("compress.wet_platens=yes").find("expected true or false"),
            std::string::npos);
  EXPECT_NE(set_error("contact.k_n=stiff").find("--set contact.k_n=stiff: expected a number"),
            std::string::npos);
}

TEST(ConfigOverride, AutoUnsetsOptionalNumbers) {
  EXPECT_FALSE(with_set({"run.dt=1e-10", "run.dt=auto"}).run.dt.has_value());
  EXPECT_FALSE(with_set({"run.dt=\"auto\""}).run.dt.has_value());
  const Config paper = load_config({(kPresets / "paper.toml").string()}, {"capillary.kappa=auto"});
  EXPECT_FALSE(paper.capillary.kappa.has_value());
  EXPECT_FALSE(with_set({"compress.wall_friction=0.3", "compress.wall_friction=auto"})
                   .compress.wall_friction.has_value());
}

TEST(ConfigOverride, Lists) {
  EXPECT_EQ(with_set({"study.friction=[0, 0.5, 1]"}).study.friction,
            (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(with_set({"study.size_ratio=[1,2]"}).study.size_ratio, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(with_set({"study.friction=0.3"}).study.friction, (std::vector<double>{0.3}));
  EXPECT_TRUE(with_set({"study.friction=[]"}).study.friction.empty());
  EXPECT_EQ(with_set({"slurm.extra=[\"#SBATCH --mem=4G\", \"#SBATCH --gres=gpu:1\"]"}).slurm.extra,
            (std::vector<std::string>{"#SBATCH --mem=4G", "#SBATCH --gres=gpu:1"}));
  EXPECT_EQ(with_set({"slurm.extra=#SBATCH --mem=4G"}).slurm.extra,
            (std::vector<std::string>{"#SBATCH --mem=4G"}));
}

TEST(ConfigOverride, Malformed) {
  EXPECT_NE(set_error("contact.k_n").find("--set contact.k_n: expected section.key=value"),
            std::string::npos);
  EXPECT_NE(set_error("k_n=5").find("--set k_n=5: the key must name its section"),
            std::string::npos);
  EXPECT_NE(set_error(".k_n=5").find("the key must name its section"), std::string::npos);
  EXPECT_NE(set_error("contact.=5").find("the key must name its section"), std::string::npos);
  EXPECT_NE(set_error("contacts.k_n=5").find("--set contacts.k_n=5: unknown section [contacts]"),
            std::string::npos);
  EXPECT_NE(set_error("contact.k_nn=5")
                .find("--set contact.k_nn=5: unknown key 'contact.k_nn' "
                      "(known keys of [contact]: k_n, k_t,"),
            std::string::npos);
}

// ------------------------------------------------------------------------------------------------
// to_toml

TEST(ConfigToml, WritesEveryKey) {
  const std::string text = to_toml(Config{});
  for (const char* line : {"[particles]",
                           "d_max = 1e-05",
                           "size_ratio = 1.0",
                           "density = 2600.0",
                           "[contact]",
                           "k_n = 1000.0",
                           "k_t = 800.0",
                           "gamma_n = 5e-05",
                           "gamma_t = 5e-05",
                           "friction = 0.4",
                           "damping = \"capped\"",
                           "damping_ratio = 1.0",
                           "[capillary]",
                           "surface_tension = 0.072",
                           "contact_angle = 0.0",
                           "lambda_prefactor = 0.9",
                           "[liquid]",
                           "volume_ratio = 0.018",
                           "mode = \"uniform\"",
                           "update_every = 1",
                           "[pack]",
                           "particles = 26000",
                           "friction = 0.0",
                           "pressure = 10000.0",
                           "packing_fraction_start = 0.3",
                           "[granule]",
                           "particles = 5000",
                           "[compress]",
                           "inertial_number = 0.001",
                           "strain_max = 0.3",
                           "relax_time = 2e-05",
                           "output_every = 1000",
                           "vtk_every = 0",
                           "wet_platens = false",
                           "[run]",
                           "dt = \"auto\"",
                           "dt_max = 1e-09",
                           "seed = 1",
                           "threads = 0",
                           "checkpoint_every = 100000",
                           "[study]",
                           "friction = []",
                           "size_ratio = []",
                           "samples = 1",
                           "jobs = 0",
                           "threads_per_job = 0",
                           "[slurm]",
                           "partition = \"\"",
                           "account = \"\"",
                           "time_limit = \"\"",
                           "extra = []"}) {
    EXPECT_NE(text.find(std::string("\n") + line + "\n"), std::string::npos) << line << "\n"
                                                                             << text;
  }
  // Unset optionals other than dt are left out, and run.spring_safety at its default (stage
  // records written before it existed still match); any other value is written.
  EXPECT_EQ(text.find("spring_safety"), std::string::npos);
  Config safer;
  safer.run.spring_safety = 0.05;
  EXPECT_NE(to_toml(safer).find("\nspring_safety = 0.05\n"), std::string::npos);
  EXPECT_EQ(parse_config(to_toml(safer), "to_toml"), safer);
  EXPECT_EQ(setting_text(Config{}, "run.spring_safety"), "0.1");
  EXPECT_EQ(setting_text(Config{}, "compress.inertial_number"), "0.001");
  EXPECT_EQ(setting_text(Config{}, "compress.nothing"), std::nullopt);
  EXPECT_EQ(text.find("kappa"), std::string::npos);
  EXPECT_EQ(text.find("platen_speed"), std::string::npos);
  EXPECT_EQ(text.find("wall_friction"), std::string::npos);
}

// ------------------------------------------------------------------------------------------------
// study.variants

TEST(ConfigVariants, ItemsAreSettingsOfTheCompression) {
  const Config c =
      with_set({"study.variants=[\"run.spring_safety=0.05\", "
                "\"contact.damping_ratio=0.2  run.spring_safety=0.2\", "
                "\"contact.damping=capped_per_mode\"]"});
  ASSERT_EQ(c.study.variants.size(), 3u);
  EXPECT_EQ(c.study.variants[1], "contact.damping_ratio=0.2  run.spring_safety=0.2");
  EXPECT_EQ(variant_overrides(c.study.variants[1], "x"),
            (std::vector<std::pair<std::string, std::string>>{{"contact.damping_ratio", "0.2"},
                                                              {"run.spring_safety", "0.2"}}));
  Config v;
  apply_variant(v, c.study.variants[1], "study.variants");
  EXPECT_EQ(v.law_parameters[kDampingRatio], 0.2);
  EXPECT_EQ(v.run.spring_safety, 0.2);
  apply_variant(v, c.study.variants[2], "study.variants");
  EXPECT_EQ(v.contact.damping, "capped_per_mode");
  EXPECT_EQ(parse_config(to_toml(c), "to_toml"), c);
}

TEST(ConfigVariants, WhatCannotVaryIsRefusedByName) {
  const auto error = [](const std::string& item) {
    return set_error("study.variants=[\"run.dt=1e-10\", \"" + item + "\"]");
  };
  for (const char* key : {"particles.size_ratio=2", "pack.particles=100", "granule.particles=10"}) {
    const std::string msg = error(key);
    EXPECT_NE(msg.find("study.variants"), std::string::npos) << msg;
    EXPECT_NE(msg.find("item 2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("changes the packing or the granule"), std::string::npos) << msg;
  }
  EXPECT_NE(error("contact.friction=0.1").find("study.friction"), std::string::npos);
  EXPECT_NE(error("run.seed=3").find("seed"), std::string::npos);
  EXPECT_NE(error("liquid.volume_ratio=0.01").find("study.liquid"), std::string::npos);
  EXPECT_NE(error("liquid.debonding_distance=0.1").find("study.liquid"), std::string::npos);
  EXPECT_NE(error("study.samples=2").find("not a study"), std::string::npos);
  // Malformed items and bad values are named as --set names them.
  EXPECT_NE(error("run.spring_safety").find("section.key=value"), std::string::npos);
  EXPECT_NE(error("").find("the item is empty"), std::string::npos);
  const std::string range = error("run.spring_safety=0.7");
  EXPECT_NE(range.find("run.spring_safety"), std::string::npos) << range;
  EXPECT_NE(range.find("in (0, 0.5]"), std::string::npos) << range;
  EXPECT_NE(error("compress.nothing=1").find("nothing"), std::string::npos);
}

TEST(ConfigToml, RoundTripIsExact) {
  EXPECT_EQ(parse_config(to_toml(Config{}), "to_toml"), Config{});
  for (const char* preset : {"paper.toml", "quick.toml"}) {
    const Config c = load_config({(kPresets / preset).string()}, {});
    EXPECT_EQ(parse_config(to_toml(c), "to_toml"), c) << preset;
  }
  Config c;
  c.particles.d_max = 0.1 + 0.2;  // 0.30000000000000004
  c.particles.size_ratio = 1.0 + std::numeric_limits<double>::epsilon();
  c.particles.density = 1e300;
  c.contact.k_n = 1.0 / 3.0;
  c.contact.gamma_n = 1e-300;
  c.contact.gamma_t = std::numeric_limits<double>::min();
  c.contact.friction = 123456789.123456789;
  c.contact.damping = "capped";
  c.capillary.kappa = 2.0 / 3.0;
  c.capillary.contact_angle = std::nextafter(std::numbers::pi / 2, 0.0);
  c.capillary.law = "willett";
  c.law_parameters.set(kBridgeViscosity, 1.0 / 7.0);
  c.liquid.mode = LiquidMode::local;
  c.liquid.update_every = 7;
  c.compress.platen_speed = 0.047;
  c.compress.wall_friction = 0.0;
  c.compress.wet_platens = true;
  c.run.dt = 3.6e-11;
  c.run.seed = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  c.run.threads = 16;
  c.study.friction = {0.0, 0.1, 0.7000000000000001};
  c.study.size_ratio = {1.0, 2.5};
  c.slurm.partition = "gpu \"fast\" \\ queue";
  c.slurm.account = "tab\there, newline\nthere, \x01 control, unicode µm";
  c.slurm.extra = {"#SBATCH --mem=4G", ""};
  const Config back = parse_config(to_toml(c), "to_toml");
  EXPECT_EQ(back, c) << to_toml(c);
  EXPECT_EQ(to_toml(back), to_toml(c));
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// The shared app CLI

namespace {

struct Argv {
  explicit Argv(std::vector<std::string> args) : strings(std::move(args)) {
    for (const auto& s : strings)
      pointers.push_back(s.c_str());
  }
  int argc() const { return static_cast<int>(pointers.size()); }
  const char* const* argv() const { return pointers.data(); }
  std::vector<std::string> strings;
  std::vector<const char*> pointers;
};

TEST(ConfigCli, ParsesTheCommonOptions) {
  CLI::App app{"agglo-test"};
  app::CommonOptions options;
  options.out_dir = "out/test";
  app::add_common_options(app, options);
  const Argv args({"agglo-test", "--config", "a.toml", "--config=b.toml", "--set", "contact.k_n=-5",
                   "--set", "liquid.mode=local", "--threads", "3", "--seed", "99", "--quiet"});
  bool ran = false;
  EXPECT_EQ(app::run_app("test", args.argc(), args.argv(), app,
                         [&] {
                           ran = true;
                           return 0;
                         }),
            0);
  EXPECT_TRUE(ran);
  EXPECT_EQ(options.config_files, (std::vector<std::string>{"a.toml", "b.toml"}));
  EXPECT_EQ(options.overrides, (std::vector<std::string>{"contact.k_n=-5", "liquid.mode=local"}));
  EXPECT_EQ(options.out_dir, "out/test");
  EXPECT_EQ(options.threads, 3);
  EXPECT_EQ(options.seed, 99u);
  EXPECT_TRUE(options.quiet);
}

TEST(ConfigCli, ResolveAppliesThreadsAndSeedLast) {
  app::CommonOptions options;
  options.config_files = {(kPresets / "quick.toml").string()};
  options.overrides = {"run.threads=2", "run.seed=5", "contact.friction=0.1"};
  Config c = app::resolve_config(options);
  EXPECT_EQ(c.run.threads, 2);
  EXPECT_EQ(c.run.seed, 5u);
  EXPECT_EQ(c.contact.friction, 0.1);
  options.threads = 4;
  options.seed = 11;
  c = app::resolve_config(options);
  EXPECT_EQ(c.run.threads, 4);
  EXPECT_EQ(c.run.seed, 11u);
  options.seed = std::numeric_limits<std::uint64_t>::max();
  EXPECT_NE(input_error([&] { app::resolve_config(options); }).find("--seed"), std::string::npos);
}

TEST(ConfigCli, HelpListsEveryOptionWithItsDefault) {
  CLI::App app{"agglo-test"};
  app::CommonOptions options;
  options.out_dir = "out/test";
  app::add_common_options(app, options);
  const Argv args({"agglo-test", "--help"});
  ::testing::internal::CaptureStdout();
  const int rc = app::run_app("test", args.argc(), args.argv(), app, [] { return 0; });
  const std::string help = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 0);
  for (const char* option : {"--help", "--config", "--set", "--out", "--threads", "--seed",
                             "--quiet", "default: out/test"})
    EXPECT_NE(help.find(option), std::string::npos) << option << "\n" << help;
  // Every option's line carries "(default: ...)" except CLI11's own --help.
  std::size_t defaults = 0;
  for (auto at = help.find("(default:"); at != std::string::npos;
       at = help.find("(default:", at + 1))
    ++defaults;
  EXPECT_EQ(defaults, 6u) << help;
}

TEST(ConfigCli, ExitCodes) {
  const auto run = [](std::vector<std::string> args, const std::function<int()>& body) {
    CLI::App app{"agglo-test"};
    app::CommonOptions options;
    app::add_common_options(app, options);
    args.insert(args.begin(), "agglo-test");
    const Argv argv(args);
    return app::run_app("test", argv.argc(), argv.argv(), app, body);
  };
  const auto ok = [] { return 0; };
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(run({"--no-such-option"}, ok), 2);
  EXPECT_EQ(run({"--threads", "-1"}, ok), 2);
  EXPECT_EQ(run({"--threads", "many"}, ok), 2);
  EXPECT_EQ(run({"--seed", "-3"}, ok), 2);
  ::testing::internal::GetCapturedStderr();

  ::testing::internal::CaptureStderr();
  EXPECT_EQ(run({"--set", "contact.k_n=-5"},
                [] {
                  app::CommonOptions o;
                  o.overrides = {"contact.k_n=-5"};
                  app::resolve_config(o);
                  return 0;
                }),
            2);
  EXPECT_EQ(run({}, []() -> int { throw RunError("the granule blew up at step 12"); }), 1);
  EXPECT_EQ(run({}, []() -> int { throw std::runtime_error("disk full"); }), 1);
  EXPECT_EQ(run({}, [] { return 0; }), 0);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("agglo-test: error: --set contact.k_n=-5: must be > 0 (N/m)\n"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("agglo-test: error: the granule blew up at step 12\n"), std::string::npos)
      << err;
  EXPECT_NE(err.find("agglo-test: error: disk full\n"), std::string::npos) << err;
}

}  // namespace
}  // namespace agglo

namespace agglo {
namespace {

TEST(ConfigReference, DocsConfigMdIsCurrent) {
  const fs::path path = fs::path(AGGLO_SOURCE_DIR) / "docs" / "config.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Not EXPECT_EQ: the two whole files would fill the log.
  EXPECT_TRUE(file == config_reference())
      << "docs/config.md is behind the schema: agglo-run --config-reference > docs/config.md";
}

TEST(ConfigReference, EveryKeyHasItsDefaultRangeAndMeaning) {
  const std::string text = config_reference();
  std::istringstream lines(text);
  std::string line, section;
  std::size_t keys = 0;
  while (std::getline(lines, line)) {
    if (line.starts_with("## [")) section = line.substr(4, line.size() - 5);
    if (!line.starts_with("| `")) continue;
    // | `key` | default | allowed | meaning |: five bars, no empty cell.
    std::vector<std::string> cells;
    std::size_t from = 1;
    for (std::size_t bar; (bar = line.find(" |", from)) != std::string::npos; from = bar + 2)
      cells.push_back(line.substr(from, bar - from));
    ASSERT_EQ(cells.size(), 4u) << line;
    for (const std::string& cell : cells)
      EXPECT_NE(cell.find_first_not_of(' '), std::string::npos) << line;
    const std::string name = cells[0].substr(2, cells[0].size() - 3);
    // The default it shows is the one a run takes.
    const auto value = setting_text(Config{}, section + "." + name);
    if (value) {
      EXPECT_EQ(cells[1], " `" + *value + "`") << line;
    }
    ++keys;
  }
  EXPECT_GE(keys, 50u);
  EXPECT_NE(text.find("| `law` | `\"richefeu\"` | one of \"richefeu\", \"willett\" |"),
            std::string::npos);
  EXPECT_NE(text.find("| `k_n` | `1000.0` | a number > 0 (N/m) |"), std::string::npos);
}

}  // namespace
}  // namespace agglo
