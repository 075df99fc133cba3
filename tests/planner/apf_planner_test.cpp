// The APF planner: it only ever commands what the model can fly, its plan IS the model's
// prediction (no smoothing), attraction steers toward the target, repulsion acts only on the
// teammates the priority rule names, and terrain pushes it up.
#include "planner/apf_planner.h"
#include "planner/priority.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>

namespace uavsim {
namespace {

// a world without Bullet: all UAVs in a list, terrain from a function
class FakeWorld : public WorldQuery {
 public:
  std::vector<KinState>* uavs = nullptr;
  std::function<double(double, double)> ground = [](double, double) { return 0.0; };
  double top = 0.0;
  void uavs_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   std::vector<int>& out) const override {
    for (std::size_t i = 0; i < uavs->size(); ++i) {
      const Eigen::Vector3d& p = (*uavs)[i].pos_m;
      if ((p.array() >= lo.array() - 50).all() && (p.array() <= hi.array() + 50).all())
        out.push_back(int(i));
    }
  }
  void uavs_within(const Eigen::Vector3d& c, double r, std::vector<int>& out) const override {
    for (std::size_t i = 0; i < uavs->size(); ++i)
      if (((*uavs)[i].pos_m - c).norm() <= r) out.push_back(int(i));
  }
  void obstacles_in_box(const Eigen::Vector3d&, const Eigen::Vector3d&,
                        std::vector<int>&) const override {}
  double terrain_height_below(const Eigen::Vector3d& p, double) const override {
    return ground(p.x(), p.y());
  }
  double terrain_max_z() const override { return top; }
};

// the simulator's plan stage in miniature: teammates seen through their committed paths once
// decided this tick, else through their last command held
struct Rig {
  std::vector<Airframe> air;
  std::vector<KinState> st;
  std::vector<Prediction> pred;  // committed (decided) or held
  std::vector<bool> decided;
  Avoidance av;
  ModelKind model;
  Priority prio;
  FakeWorld world;
  ApfPlanner planner;
  std::vector<Teammate> mates;

  explicit Rig(std::vector<KinState> states, Avoidance a = Avoidance::kPriority,
               ModelKind m = ModelKind::kPaper)
      : air(states.size()),
        st(std::move(states)),
        pred(st.size()),
        decided(st.size(), false),
        av(a),
        model(m),
        prio(Priority::by_index(int(st.size()))) {
    world.uavs = &st;
    ControllerSetup setup;
    setup.uavs = int(st.size());
    setup.model = model;
    setup.airframes = air;
    setup.max_speed_mps = 300;
    setup.max_radius_m = 50;
    planner.reset(setup);
    const PredictionGrid g = planner.grid();
    for (std::size_t i = 0; i < st.size(); ++i) {
      pred[i].n = g.samples;
      pred[i].pos_m[0] = st[i].pos_m;
      predict_positions(model, air[i], st[i], held_command(model, st[i]), g.sample_dt_s,
                        std::span<Eigen::Vector3d>(pred[i].pos_m.data() + 1, std::size_t(g.samples)));
    }
  }
  Decision plan(int i, const Target& tg) {
    mates.clear();
    for (std::size_t j = 0; j < st.size(); ++j) {
      if (int(j) == i) continue;
      mates.push_back(Teammate{
          int(j), &st[j], &air[j], st[j].speed_mps * heading_vector(st[j].pitch_rad, st[j].yaw_rad),
          view_of(pred[j]), bool(decided[j]), must_avoid(av, prio, i, int(j))});
    }
    Observation obs;
    obs.uav = i;
    obs.rank = i;
    obs.dt_s = 0.1;
    obs.model = model;
    obs.state = &st[std::size_t(i)];
    obs.airframe = &air[std::size_t(i)];
    obs.target = tg;
    obs.teammates = mates;
    obs.world = &world;
    obs.grid = planner.grid();
    const Decision d = planner.decide(obs);
    pred[std::size_t(i)] = d.path;
    decided[std::size_t(i)] = true;
    return d;
  }
};

KinState at(double x, double y, double z, double yaw_deg, double v = 160) {
  KinState k;
  k.pos_m = {x, y, z};
  k.yaw_rad = yaw_deg * std::numbers::pi / 180;
  k.speed_mps = v;
  return k;
}

Target velocity(const Eigen::Vector3d& v) {
  Target t;
  t.kind = Target::Kind::kVelocity;
  t.vel_mps = v;
  return t;
}

Target slot(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  Target t;
  t.kind = Target::Kind::kSlot;
  t.pos_m = p;
  t.vel_mps = v;
  return t;
}

TEST(ApfPlanner, ThePlanIsTheModelsOwnPredictionOfAFlyableTrend) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Rig r({at(0, 0, 1000, 180 * u(rng), 130 + 60 * (u(rng) + 1))});
    const Airframe a;
    r.st[0].pitch_rad = 0.5 * u(rng);
    Target tg =
        slot({2000 * u(rng), 2000 * u(rng), 1000 + 300 * u(rng)}, {150 * u(rng), 150 * u(rng), 0});
    const Decision d = r.plan(0, tg);
    for (auto v : {d.command.f.f_l, d.command.f.f_pitch, d.command.f.f_yaw}) ASSERT_TRUE(v >= -1 && v <= 1);
    ASSERT_FALSE(trend_is_redundant(a, r.st[0], d.command.f)) << "trial " << trial;
    KinState k = r.st[0];
    for (int s = 1; s <= r.pred[0].n; ++s) {
      k = step(a, k, d.command.f, r.planner.params().sample_dt_s);
      // the tabulated primitive is the model's step to rounding (models/primitives.h)
      ASSERT_LT((k.pos_m - r.pred[0].pos_m[s]).norm(), 1e-6) << "trial " << trial << " sample " << s;
    }
  }
}

TEST(ApfPlanner, WingmanSpeedsUpBehindItsSlotAndBrakesAheadOfIt) {
  const Eigen::Vector3d v_slot(160, 0, 0);
  {
    Rig r({at(0, 0, 1000, 0)});
    EXPECT_EQ(r.plan(0, slot({300, 0, 1000}, v_slot)).command.f.f_l, 1);
  }
  {
    Rig r({at(0, 0, 1000, 0)});
    EXPECT_EQ(r.plan(0, slot({-300, 0, 1000}, v_slot)).command.f.f_l, -1);
  }
  {
    Rig r({at(0, 0, 1000, 0)});  // slot to the left (north of an east-bound UAV): turn left
    EXPECT_EQ(r.plan(0, slot({0, 300, 1000}, v_slot)).command.f.f_yaw, 1);
  }
  {
    Rig r({at(0, 0, 1000, 0)});  // slot above: pitch up
    EXPECT_EQ(r.plan(0, slot({0, 0, 1100}, v_slot)).command.f.f_pitch, 1);
  }
  {
    Rig r({at(0, 0, 1000, 0)});  // on its slot at its speed: hold
    EXPECT_EQ(r.plan(0, slot({0, 0, 1000}, v_slot)).command.f, (Trend{0, 0, 0}));
  }
}

TEST(ApfPlanner, LowerPriorityUavAvoidsAHeadOnSeniorAndIgnoresAJuniorByTheRule) {
  // UAV 0 flies west at UAV 1, which wants to fly east straight through it
  std::vector<KinState> s = {at(600, 0, 1000, 180), at(0, 0, 1000, 0)};
  const Target east = velocity({160, 0, 0}), west = velocity({-160, 0, 0});
  {
    Rig r(s, Avoidance::kPriority);
    r.plan(0, west);
    const Decision d = r.plan(1, east);
    EXPECT_FALSE(d.command.f.f_pitch == 0 && d.command.f.f_yaw == 0) << "the junior must deviate";
  }
  {
    // the senior ignores the junior: its decision is the same with the junior present or not
    Rig with(s, Avoidance::kPriority), alone({s[0]}, Avoidance::kPriority);
    EXPECT_EQ(with.plan(0, west).command.f, alone.plan(0, west).command.f);
    EXPECT_EQ(with.plan(0, west).command.f, (Trend{0, 0, 0}));
  }
  {
    Rig r(s, Avoidance::kNone);
    r.plan(0, west);
    EXPECT_EQ(r.plan(1, east).command.f, (Trend{0, 0, 0})) << "no avoidance: straight on";
  }
  {
    Rig r(s, Avoidance::kMutual);  // the senior now avoids too
    EXPECT_FALSE(r.plan(0, west).command.f == (Trend{0, 0, 0}));
  }
}

// Decision::no_way_out: every candidate predicts contact. A head-on senior 150 m away, closing
// at 320 m/s, leaves the junior none (they meet within half a second); at 700 m the junior has
// one, and so does a senior, which ignores its junior
TEST(ApfPlanner, AJuniorWithEveryCandidateInContactSaysItHasNoWayOut) {
  const Target east = velocity({160, 0, 0}), west = velocity({-160, 0, 0});
  for (const double gap : {150.0, 700.0}) {
    Rig r({at(gap, 0, 1000, 180), at(0, 0, 1000, 0)}, Avoidance::kPriority);
    EXPECT_FALSE(r.plan(0, west).no_way_out) << "a senior ignores its junior";
    const Decision d = r.plan(1, east);
    EXPECT_EQ(d.no_way_out, gap < 200) << "gap " << gap << " m, cost " << d.cost;
    EXPECT_TRUE(d.avoiding);
  }
}

// A head-on senior straight ahead on the junior's level: climbing and diving, and turning left
// and right, cost the same in exact arithmetic, and in floating point they come out a few ulps
// apart, whichever way rounding went at that position. Such a tie goes by the tie rank (the
// first in all_trends() order: f = +1 before -1), not by the rounding: the same command wherever
// along the line of approach the pair meets. (Before the tie rule the junior climbed at some
// of these positions and dived at others.)
TEST(ApfPlanner, ATieInExactArithmeticGoesByTheRankNotTheRounding) {
  const Target east = velocity({160, 0, 0}), west = velocity({-160, 0, 0});
  int deviated = 0;
  for (int k = 0; k < 40; ++k) {
    const double x = 0.37 * k;  // the pair's meeting point moves along the line, the symmetry stays
    Rig r({at(x + 700, 0, 1000, 180), at(x, 0, 1000, 0)}, Avoidance::kPriority);
    r.plan(0, west);
    const Trend f = r.plan(1, east).command.f;
    if (f.f_pitch == 0 && f.f_yaw == 0) continue;
    ++deviated;
    EXPECT_GE(f.f_pitch, 0) << "at x " << x << ": a dive where the tie says climb";
    EXPECT_GE(f.f_yaw, 0) << "at x " << x << ": a right turn where the tie says left";
  }
  EXPECT_GT(deviated, 30) << "the junior avoids at most of these positions";
}

// The straight-line miss of a pair: the other from this one at their nearest approach (now,
// when they are not closing), level
Eigen::Vector2d straight_miss(const Eigen::Vector3d& pi, const Eigen::Vector3d& vi,
                              const Eigen::Vector3d& pj, const Eigen::Vector3d& vj) {
  const Eigen::Vector2d r = (pj - pi).head<2>(), w = (vj - vi).head<2>();
  const double t = w.squaredNorm() > 0 ? std::max(0.0, -r.dot(w) / w.squaredNorm()) : 0.0;
  return r + w * t;
}

Eigen::Vector3d turned(const Eigen::Vector3d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

// A stranger's yaw sense turns each UAV away from the side the other passes on: a small turn in
// its sense, by either UAV alone, widens the straight-line miss (d|m|^2 = 2 t |v x m| d(angle) to
// first order), wherever the two are and however they fly, as long as they are closing
TEST(ApfPlanner, AStrangersYawSenseWidensTheMissForEitherUav) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-2000, 2000), yaw(-std::numbers::pi, std::numbers::pi),
      speed(100, 200);
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d pi(pos(rng), pos(rng), 1000), pj(pos(rng), pos(rng), 1000);
    const Eigen::Vector3d vi = turned({speed(rng), 0, 0}, yaw(rng)),
                          vj = turned({speed(rng), 0, 0}, yaw(rng));
    const Eigen::Vector2d r = (pj - pi).head<2>(), w = (vj - vi).head<2>();
    const double t = -r.dot(w) / w.squaredNorm();
    const double miss = straight_miss(pi, vi, pj, vj).norm();
    if (t < 1 || miss <= 10) continue;  // not closing, or no side (a tenth of contact)
    ++checked;
    const int si = ApfPlanner::stranger_yaw_sense(pi, vi, pj, vj, 100);
    const int sj = ApfPlanner::stranger_yaw_sense(pj, vj, pi, vi, 100);
    const double d = 1e-4;  // rad, f_yaw = +1 turns left (the yaw grows)
    EXPECT_GT(straight_miss(pi, turned(vi, si * d), pj, vj).norm(), miss) << "pair " << k;
    EXPECT_GT(straight_miss(pi, vi, pj, turned(vj, sj * d)).norm(), miss) << "pair " << k;
    EXPECT_LT(straight_miss(pi, turned(vi, -si * d), pj, vj).norm(), miss) << "pair " << k;
  }
  EXPECT_GT(checked, 500);
  // dead ahead, or within a tenth of contact of it (here 9 m to the left of each), there is no
  // side to keep: both turn right, as a head-on pair does
  const Eigen::Vector3d a(0, 0, 1000), east(100, 0, 0), west(-100, 0, 0);
  for (const Eigen::Vector3d& b :
       {Eigen::Vector3d(3000, 0, 1000), Eigen::Vector3d(3000, 9, 1000)}) {
    EXPECT_EQ(ApfPlanner::stranger_yaw_sense(a, east, b, west, 100), -1);
    EXPECT_EQ(ApfPlanner::stranger_yaw_sense(b, west, a, east, 100), -1);
  }
  EXPECT_EQ(ApfPlanner::stranger_yaw_sense(a, east, Eigen::Vector3d(3000, -9, 1000), west, 100),
            -1);
  // head-on, each a little to the other's right (u107 and u534 in the swarm sweep's variant 68,
  // which met 152 m apart on this side and crossed to 100 m by both turning right): both turn left
  const Eigen::Vector3d b_right(3000, -150, 1000);
  EXPECT_EQ(ApfPlanner::stranger_yaw_sense(a, east, b_right, west, 100), 1);
  EXPECT_EQ(ApfPlanner::stranger_yaw_sense(b_right, west, a, east, 100), 1);
}

// a teammate to avoid whose path is not given (Teammate::path empty: a controller's own test rig)
// is avoided where it is, held still: the same as a teammate whose path stays put
TEST(ApfPlanner, ATeammateWithoutAPathIsAvoidedWhereItIs) {
  std::vector<KinState> s = {at(400, 0, 1000, 180, 130), at(0, 0, 1000, 0)};  // in its way
  Rig r(s, Avoidance::kMutual);
  auto decide = [&](PathView path) {
    Teammate t{0, &r.st[0], &r.air[0], Eigen::Vector3d::Zero(), path, false, true};
    r.mates.assign(1, t);
    Observation obs;
    obs.uav = 1;
    obs.rank = 1;
    obs.dt_s = 0.1;
    obs.state = &r.st[1];
    obs.airframe = &r.air[1];
    obs.target = velocity({160, 0, 0});
    obs.teammates = r.mates;
    obs.world = &r.world;
    obs.grid = r.planner.grid();
    return r.planner.decide(obs);
  };
  Prediction still;
  still.n = r.planner.grid().samples;
  for (int k = 0; k <= still.n; ++k) still.pos_m[static_cast<std::size_t>(k)] = r.st[0].pos_m;
  const Decision without = decide(PathView{}), held = decide(view_of(still));
  Rig alone({s[1]}, Avoidance::kMutual);
  EXPECT_EQ(alone.plan(0, velocity({160, 0, 0})).command.f, (Trend{0, 0, 0}));
  EXPECT_FALSE(without.command.f == (Trend{0, 0, 0})) << "it must not fly straight into it";
  EXPECT_EQ(without.command.f, held.command.f);
  EXPECT_EQ(without.cost, held.cost);
}

TEST(ApfPlanner, TerrainAheadMakesItLeaveTheStraightPath) {
  // a wall of terrain 1 km ahead (within the 8 s look-ahead at 160 m/s), 800 m high
  Rig r({at(0, 0, 300, 0)});
  r.world.ground = [](double x, double) { return x > 1000 ? 800.0 : 0.0; };
  r.world.top = 800;
  const Decision d = r.plan(0, velocity({160, 0, 0}));
  EXPECT_TRUE(d.command.f.f_pitch == 1 || d.command.f.f_yaw != 0) << "climb or turn away, not straight on";
  EXPECT_NE(d.command.f.f_l, -1) << "braking only shortens what it sees, it is no escape";
  // the same over flat ground: straight and level
  Rig flat({at(0, 0, 300, 0)});
  EXPECT_EQ(flat.plan(0, velocity({160, 0, 0})).command.f, (Trend{0, 0, 0}));
  // terrain rising under it: climb (turning does not help over a plateau)
  Rig plateau({at(0, 0, 300, 0)});
  plateau.world.ground = [](double, double) { return 200.0; };
  plateau.world.top = 200;
  EXPECT_EQ(plateau.plan(0, velocity({160, 0, 0})).command.f.f_pitch, 1);
}

TEST(ApfPlanner, PointMassTurnsAtOnceTowardItsTarget) {
  Rig r({at(0, 0, 1000, 180)}, Avoidance::kPriority, ModelKind::kPointMass);
  Target t;
  t.kind = Target::Kind::kArea;
  t.pos_m = {5000, 0, 1000};
  t.speed_mps = 160;
  const Decision d = r.plan(0, t);
  EXPECT_NEAR(d.command.vel_mps.x(), 160, 1e-9);  // reversed in one tick
  EXPECT_NEAR(d.command.vel_mps.y(), 0, 1e-9);
}

TEST(ApfParams, ValidateNamesTheField) {
  ApfParams p;
  EXPECT_EQ(p.validate(), "");
  p.sample_dt_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(p.validate().rfind("sample_dt_s", 0), 0u);
  p = ApfParams{};
  p.horizon_s = 100;
  EXPECT_EQ(p.validate().rfind("horizon_s", 0), 0u);
}

}  // namespace
}  // namespace uavsim
