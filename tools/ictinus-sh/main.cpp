// ictinus-sh: spherical-harmonic lighting of an environment map, a thin main over
// shlight's projection (Ramamoorthi & Hanrahan 2001).
//
//   ictinus-sh project IMAGE [--layout latlong|angular|paraboloid|cube] [--window none|hanning|lanczos] [--json]
//   ictinus-sh irradiance IMAGE --normal x,y,z [--layout ...] [--json]
//
// On bad input it prints one line naming the input and the problem and exits 1.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/projection.hpp>
#include <ictinus/shlight/sh.hpp>

#include <CLI/CLI.hpp>
#include <cli.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace ictinus;
using namespace ictinus::shlight;

int fail(const std::string& message) {
  std::fprintf(stderr, "ictinus-sh: %s\n", message.c_str());
  return 1;
}

constexpr const char* kOrder[kShCoefficients] = {"(0,0)",  "(1,-1)", "(1,0)", "(1,1)", "(2,-2)",
                                                 "(2,-1)", "(2,0)",  "(2,1)", "(2,2)"};

const char* kDescription =
    "Spherical-harmonic (order 3, 9 RGB coefficients) lighting of an HDR environment map.\n"
    "\n"
    "  project     the radiance coefficients L_lm = sum L(texel) Y_lm(dir) solid_angle(texel),\n"
    "              in the order (l,m) = (0,0) (1,-1) (1,0) (1,1) (2,-2) (2,-1) (2,0) (2,1) (2,2)\n"
    "  irradiance  E(n) = sum A_l L_lm Y_lm(n), A = (pi, 2pi/3, pi/4); a white Lambertian\n"
    "              surface shows E / pi\n"
    "\n"
    "Basis: Ramamoorthi & Hanrahan 2001 eq. 3 in the SDK's coordinates (right-handed, +Y up):\n"
    "Y(1,-1) ~ y, Y(1,0) ~ z, Y(1,1) ~ x. Layouts (pixel rows top to bottom):\n"
    "  latlong     2:1; top +Y, centre column -Z, u=0.75 +X, u=0.25 -X\n"
    "  angular     1:1 light probe; centre -Z, right +X, up +Y, circle edge +Z\n"
    "  paraboloid  1:1 upper hemisphere; centre +Y, right +X, down +Z, edge = horizon\n"
    "  cube        6:1 strip, faces +X -X +Y -Y +Z -Z in OpenGL cube-map orientation\n"
    "Images: .exr .hdr (linear) or .png .jpg (value/255, no sRGB decoding).";

Result<vec3> parse_normal(const std::string& text) {
  float x = 0, y = 0, z = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%f,%f,%f%c", &x, &y, &z, &tail) != 3)
    return make_error("--normal", "expected x,y,z (three comma-separated numbers), got '" + text + "'");
  const vec3 n(x, y, z);
  if (!is_finite(n) || glm::length(n) < 1e-12f) return make_error("--normal", "must be a finite non-zero vector");
  return glm::normalize(n);
}

nlohmann::json rgb(const vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription, "ictinus-sh"};
  cli::show_defaults(app);
  app.require_subcommand(1);
  std::string image_path, layout_name = "latlong", normal_text, window_name = "none";
  bool json = false;
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("image", image_path, "environment map (.exr .hdr .png .jpg)")->required();
    sub->add_option("--layout", layout_name, "latlong | angular | paraboloid | cube")->capture_default_str();
    sub->add_flag("--json", json, "print JSON instead of text");
    sub->add_option("--window", window_name, "damp band 2 against ringing: none | hanning | lanczos (Sloan 2008)")
        ->check(CLI::IsMember({"none", "hanning", "lanczos"}))
        ->capture_default_str();
  };
  CLI::App* project = app.add_subcommand("project", "print the 9 RGB radiance coefficients");
  add_common(project);
  CLI::App* irradiance = app.add_subcommand("irradiance", "print the SH irradiance at a normal");
  add_common(irradiance);
  irradiance->add_option("--normal", normal_text, "surface normal x,y,z (normalized here)")->required();
  if (auto exit = cli::parse(app, argc, argv)) return *exit;

  const auto layout = parse_layout(layout_name);
  if (!layout) return fail("--layout: unknown layout '" + layout_name + "' (latlong, angular, paraboloid, cube)");
  vec3 normal(0.0f, 1.0f, 0.0f);
  if (irradiance->parsed()) {
    auto n = parse_normal(normal_text);
    if (!n) return fail(n.error().message);
    normal = *n;
  }
  auto image = load_image_float(image_path);
  if (!image) return fail(image.error().message);
  // The check ictinus-sky encode makes: radiance cannot be negative (or NaN).
  if (auto valid = validate_radiance(*image, image_path, Reporter::stderr_reporter()); !valid)
    return fail(valid.error().message);
  auto sh = project_environment(*image, *layout, image_path);
  if (!sh) return fail(sh.error().message);
  sh_apply_window(*sh, window_name == "hanning"   ? ShWindow::kHanning
                       : window_name == "lanczos" ? ShWindow::kLanczos
                                                  : ShWindow::kNone);

  nlohmann::json doc = {{"image", image_path},
                        {"layout", to_string(*layout)},
                        {"size", {image->width, image->height}},
                        {"axis_convention", axis_convention(*layout)},
                        {"window", window_name},
                        {"basis", "real SH, Ramamoorthi & Hanrahan 2001 eq. 3: Y(1,-1)~y, Y(1,0)~z, Y(1,1)~x"}};
  if (project->parsed()) {
    nlohmann::json coefficients = nlohmann::json::array();
    for (int i = 0; i < kShCoefficients; ++i) coefficients.push_back(rgb((*sh)[i]));
    doc["order"] = kOrder;
    doc["coefficients"] = coefficients;
    if (json) {
      std::printf("%s\n", doc.dump(2).c_str());
    } else {
      std::printf("# %s (%s, %dx%d); %s\n# (l,m)     r            g            b\n", image_path.c_str(),
                  to_string(*layout), image->width, image->height, axis_convention(*layout));
      for (int i = 0; i < kShCoefficients; ++i)
        std::printf("%-8s % .6e % .6e % .6e\n", kOrder[i], (*sh)[i].x, (*sh)[i].y, (*sh)[i].z);
    }
  } else {
    const vec3 e = sh_irradiance(*sh, normal);
    doc["normal"] = rgb(normal);
    doc["irradiance"] = rgb(e);
    if (json)
      std::printf("%s\n", doc.dump(2).c_str());
    else
      std::printf("irradiance at (%g, %g, %g): %.6e %.6e %.6e\n", normal.x, normal.y, normal.z, e.x, e.y, e.z);
  }
  return 0;
}
