// rtmesh regularize IN.json — weights that make a triangulation regular.
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <system_error>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "rt_mesh/asset/json.h"
#include "rt_mesh/core/weights.h"

int cmd_regularize(const std::vector<std::string>& argv) {
  cli::Args args("regularize", "rtmesh regularize IN.json [--method lp|lift|auto] [--objective paper|margin] [--json]",
                 R"(Reads {"points": [[x,y],...], "triangles": [[i,j,k],...]}, a triangulation of the points'
convex hull, and computes weights that make it the regular triangulation of the weighted
points. The weights are verified (the exact regular triangulation of the points rebuilds the input) before they are reported.
When the triangulation is not regular it says so and names the failing edges.
Exit 0 when regular, 1 when not regular or on bad input, 2 on usage errors.)");
  args.positional("IN.json", "the triangulation")
      .option("--method", "lp|lift|auto", "lift: Maxwell-Cremona lifting (uniform stresses); lp: CLP; auto: lift, else LP", "auto")
      .option("--objective", "paper|margin", "LP objective: minimize the sum of weights, or maximize the smallest margin", "paper")
      .option("--eps", "E", "edge margin for the paper objective (stress units, unit-scaled points)", "0.001")
      .flag("--json", "print one JSON object on stdout");
  if (!args.parse(argv)) return 0;

  rtm::WeightOptions opt;
  const std::string method = args.get("--method"), objective = args.get("--objective");
  if (method == "lp") opt.method = rtm::WeightMethod::lp;
  else if (method == "lift") opt.method = rtm::WeightMethod::lift;
  else if (method == "auto") opt.method = rtm::WeightMethod::automatic;
  else throw cli::UsageError{"regularize: --method must be lp, lift or auto, got '" + method + "'"};
  if (objective == "paper") opt.objective = rtm::LpObjective::paper;
  else if (objective == "margin") opt.objective = rtm::LpObjective::margin;
  else throw cli::UsageError{"regularize: --objective must be paper or margin, got '" + objective + "'"};
  opt.eps = args.number("--eps");
  if (!(opt.eps > 0)) throw cli::UsageError{"regularize: --eps must be > 0"};

  const std::string path = args.get("IN.json");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw cli::Failure{path + ": cannot open (" + std::generic_category().message(errno) + ")"};
  std::stringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw cli::Failure{path + ": read error"};
  auto t = rtm::parse_triangulation_json(buf.str(), path);
  if (!t) throw cli::Failure{t.error().message};
  auto r = rtm::regularize(*t, opt);
  if (!r) throw cli::Failure{path + ": " + r.error().message};

  if (args.flag_set("--json")) {
    nlohmann::json j;
    j["regular"] = r->regular;
    j["method"] = r->method;
    j["points"] = t->points.size();
    j["triangles"] = t->triangles.size();
    if (r->regular) {
      j["weights"] = r->weights;
      j["min_margin"] = r->min_margin;
    } else {
      nlohmann::json edges = nlohmann::json::array();
      for (const auto& e : r->failed_edges) edges.push_back({e.a, e.b});
      j["failed_edges"] = edges;
    }
    cli::print_json(j);
  } else if (r->regular) {
    std::printf("regular (%s, smallest edge margin %.3g); weights:\n", r->method.c_str(), r->min_margin);
    for (std::size_t i = 0; i < r->weights.size(); ++i) std::printf("%zu %.17g\n", i, r->weights[i]);
  } else {
    std::printf("not regular: %zu edge(s) cannot be made locally convex together:", r->failed_edges.size());
    for (const auto& e : r->failed_edges) std::printf(" (%u,%u)", e.a, e.b);
    std::printf("\n");
  }
  if (!r->regular) {
    // Exit 1 with the one-line reason on stderr, like every other failure.
    std::string edges;
    for (std::size_t i = 0; i < r->failed_edges.size() && i < 8; ++i)
      edges += (i ? "," : "") + std::string("(") + std::to_string(r->failed_edges[i].a) + "," +
               std::to_string(r->failed_edges[i].b) + ")";
    if (r->failed_edges.size() > 8) edges += ",...";
    std::fprintf(stderr, "rtmesh regularize: %s: not regular: edges %s cannot be made locally convex together\n",
                 path.c_str(), edges.c_str());
  }
  return r->regular ? 0 : 1;
}
