// The laws' own parameters (laws/law_parameter.hpp): each declared once in its law's file, and from
// there a key of the configuration with its default, range and doc, a line of docs/config.md, a
// value in to_toml, and a field of the checkpoint by name.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "agglo/base/errors.hpp"
#include "agglo/experiments/compression.hpp"
#include "agglo/experiments/lattice.hpp"
#include "agglo/laws/bridge_richefeu.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/laws/elastic_material.hpp"
#include "agglo/laws/normal_hertz.hpp"
#include "agglo/laws/tangential_mindlin.hpp"
#include "agglo/setup/config.hpp"

namespace agglo {
namespace {

TEST(LawParameters, EveryListedLawsParametersAreRegisteredOnce) {
  std::set<std::string> names;
  for (const LawParameter* p : law_parameters()) {
    EXPECT_TRUE(names.insert(p->name()).second) << p->name() << " declared twice";
    EXPECT_EQ(find_law_parameter(p->name()), p);
    EXPECT_TRUE(p->admits(p->default_value)) << p->name();
    EXPECT_FALSE(p->doc.empty()) << p->name();
  }
  // The ones the laws of today declare, the shared ones once: the elastic constants although
  // Hertz and Mindlin both list them, zeta although three damping laws do.
  EXPECT_EQ(names, (std::set<std::string>{"contact.damping_ratio", "contact.youngs_modulus",
                                          "contact.poisson_ratio", "capillary.lambda_prefactor",
                                          "capillary.viscosity"}));
  EXPECT_EQ(HertzNormal::parameters[0], MindlinTangential::parameters[0]);
  EXPECT_EQ(RatioDamping::parameters[0], CappedPerModeDamping::parameters[0]);
  EXPECT_EQ(find_law_parameter("contact.k_n"), nullptr);  // a typed key of config.hpp
}

TEST(LawParameters, AreKeysWithTheDefaultRangeAndDocTheirLawDeclares) {
  const Config defaults;
  const std::string reference = config_reference();
  for (const LawParameter* p : law_parameters()) {
    SCOPED_TRACE(p->name());
    EXPECT_EQ(defaults.law_parameters[*p], p->default_value);
    EXPECT_EQ(setting_text(defaults, p->name()).has_value(), true);
    EXPECT_NE(reference.find(std::string(p->doc)), std::string::npos);
    // Written by to_toml at its default only where older records hold it.
    const std::string line = std::string(p->key) + " = ";
    EXPECT_EQ(to_toml(defaults).find("\n" + line) != std::string::npos, p->recorded_at_default);
  }
  // Set, checked against the declared range, and written back.
  const Config c = load_config({}, {"contact.youngs_modulus=2e9", "capillary.viscosity=0.01",
                                    "capillary.lambda_prefactor=1.2"});
  EXPECT_EQ(c.law_parameters[kYoungsModulus], 2e9);
  EXPECT_EQ(c.law_parameters[kBridgeViscosity], 0.01);
  EXPECT_EQ(c.law_parameters[kLambdaPrefactor], 1.2);
  EXPECT_EQ(c.law_parameters[kPoissonRatio], kPoissonRatio.default_value);
  EXPECT_EQ(parse_config(to_toml(c), "resolved"), c);
  EXPECT_NE(to_toml(c).find("youngs_modulus = 2000000000.0"), std::string::npos) << to_toml(c);
  try {
    load_config({}, {"contact.poisson_ratio=-0.1"});
    ADD_FAILURE() << "a Poisson's ratio below 0 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set contact.poisson_ratio=-0.1: must be in [0, 0.5)"),
              std::string::npos)
        << e.what();
  }
}

// A checkpoint carries the laws' parameters by name: a resumed run has the values it was run
// with, a parameter this build's laws do not declare is refused by name, and a value outside its
// law's range is refused as damage.
class LawParameterCheckpoint : public ::testing::Test {
 protected:
  static Config wet_config() {
    Config c;
    c.particles.d_max = 10e-6;
    c.contact.damping = "capped";
    c.law_parameters.set(kBridgeViscosity, 2e-3);
    c.law_parameters.set(kLambdaPrefactor, 0.8);
    c.compress.platen_speed = 0.05;
    c.compress.strain_max = 0.01;
    c.compress.relax_time = 1e-7;
    return c;
  }
  static std::string saved() {
    CompressionTest test(wet_config(), fcc_ball(15e-6, 5e-6, 0.001, 2600.0));
    test.advance(100);
    return test.save();
  }
  // The payload with the bytes `from` replaced by `to` (of the same length), at their one place.
  static std::string patched(std::string payload, const std::string& from, const std::string& to) {
    const std::size_t at = payload.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    EXPECT_EQ(payload.find(from, at + 1), std::string::npos) << from << " twice";
    payload.replace(at, from.size(), to);
    return payload;
  }
  static std::string refusal(const std::string& payload) {
    try {
      CompressionTest::load(payload, "memory");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(LawParameterCheckpoint, ResumesWithTheValuesItWasRunWith) {
  const auto resumed = CompressionTest::load(saved(), "memory");
  const ContactParams& c = resumed->simulation().params();
  EXPECT_EQ(c.laws[kBridgeViscosity], 2e-3);
  EXPECT_EQ(c.laws[kLambdaPrefactor], 0.8);
  EXPECT_EQ(c.laws[kYoungsModulus], kYoungsModulus.default_value);
}

TEST_F(LawParameterCheckpoint, AnUnknownOrOutOfRangeParameterIsRefusedByName) {
  const std::string payload = saved();
  const std::string unknown =
      refusal(patched(payload, "capillary.viscosity", "capillary.fluidity!"));
  EXPECT_NE(unknown.find("the law parameter capillary.fluidity!, which no law of this build "
                         "declares"),
            std::string::npos)
      << unknown;
  // The value follows its name: Poisson's ratio 0.25 made 0.75, outside [0, 0.5).
  const std::string name = "contact.poisson_ratio";
  std::string value(sizeof(double), '\0');
  const double quarter = 0.25, three_quarters = 0.75;
  std::memcpy(value.data(), &quarter, sizeof quarter);
  std::string bad(sizeof(double), '\0');
  std::memcpy(bad.data(), &three_quarters, sizeof three_quarters);
  const std::string out_of_range = refusal(patched(payload, name + value, name + bad));
  EXPECT_NE(out_of_range.find("damaged (contact.poisson_ratio = 0.75)"), std::string::npos)
      << out_of_range;
}

}  // namespace
}  // namespace agglo
