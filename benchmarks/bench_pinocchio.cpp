// The C benchmark's driver and its peer: the generated C against Pinocchio's C++ on the same robot.
//
// The SCARA (bench_generated.c): every generated function against rnea, crba, forwardKinematics,
// computeFrameJacobian, nonLinearEffects and aba:
//   scara_bench MODEL POOL --check                  print every result of both sides for each pool row
//   scara_bench MODEL POOL --time REPS MS           check both sides against each other on the whole
//                                                   pool (exit 3 on a mismatch), then time; prints JSON
// Every robot of derive/robots/*.toml (bench_robot.c, one instance per robot): NAME_inverse_dynamics
// and NAME_mass_matrix against rnea and crba, and (where the generated header declares them)
// NAME_inverse_dynamics_derivatives and NAME_forward_dynamics_derivatives against
// computeRNEADerivatives and computeABADerivatives, and NAME_regressor against
// computeJointTorqueRegressor (where the header declares NAME_regressor and NAME_base_parameters);
// the CasADi peers (its textbook recursion and CasADi's Jacobian of it) beside them; the same check
// first:
//   scara_bench --robot NAME MODEL POOL --check | --time REPS MS
//   scara_bench --robots                            list the robots built in: name, nq, np
//
// MODEL is the Pinocchio model that harness.py serialises from tests/reference.py::pinocchio_model,
// or for a URDF arm from pinocchio.buildModelFromUrdf of the same file (joint kinds, placements,
// inertias, armature, gravity, the tool frame, the friction the generated code adds) followed by
// the parameter vector p of the generated code; POOL has one input row per line: q, qd, qdd, tau
// (4 nq numbers). Pinocchio is compiled here from its headers with the very
// flags of the generated code, over a joint collection holding only the joint kinds of serial DH
// robots (revolute and prismatic about z, and the unaligned ones for the joints about -z of a
// negative joint gain; and the mimic joint, which Pinocchio's Model needs) and of the URDF arms
// (revolute about x and y, as pinocchio.buildModelFromUrdf makes them for axes along x or y; any
// other axis is RevoluteUnaligned): the algorithms are Pinocchio's own, only the compile time
// shrinks. One binary serves every robot: the robot is data.
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bench_generated.h"
#include "bench_robot.h"

template <typename S, int O>
struct BenchJointCollection
{
    typedef S Scalar;
    static constexpr int Options = O;
    typedef pinocchio::JointModelRevoluteTpl<S, O, 0> JointModelRX;
    typedef pinocchio::JointModelRevoluteTpl<S, O, 1> JointModelRY;
    typedef pinocchio::JointModelRevoluteTpl<S, O, 2> JointModelRZ;
    typedef pinocchio::JointModelPrismaticTpl<S, O, 2> JointModelPZ;
    typedef pinocchio::JointModelRevoluteUnalignedTpl<S, O> JointModelRevoluteUnaligned;
    typedef pinocchio::JointModelPrismaticUnalignedTpl<S, O> JointModelPrismaticUnaligned;
    typedef pinocchio::JointModelMimicTpl<S, O, BenchJointCollection> JointModelMimic;
    typedef boost::variant<JointModelRZ, JointModelPZ, JointModelRevoluteUnaligned, JointModelPrismaticUnaligned,
                           JointModelRX, JointModelRY, boost::recursive_wrapper<JointModelMimic>>
        JointModelVariant;
    typedef pinocchio::JointDataRevoluteTpl<S, O, 0> JointDataRX;
    typedef pinocchio::JointDataRevoluteTpl<S, O, 1> JointDataRY;
    typedef pinocchio::JointDataRevoluteTpl<S, O, 2> JointDataRZ;
    typedef pinocchio::JointDataPrismaticTpl<S, O, 2> JointDataPZ;
    typedef pinocchio::JointDataRevoluteUnalignedTpl<S, O> JointDataRevoluteUnaligned;
    typedef pinocchio::JointDataPrismaticUnalignedTpl<S, O> JointDataPrismaticUnaligned;
    typedef pinocchio::JointDataMimicTpl<S, O, BenchJointCollection> JointDataMimic;
    typedef boost::variant<JointDataRZ, JointDataPZ, JointDataRevoluteUnaligned, JointDataPrismaticUnaligned,
                           JointDataRX, JointDataRY, boost::recursive_wrapper<JointDataMimic>>
        JointDataVariant;
};

typedef pinocchio::ModelTpl<double, 0, BenchJointCollection> Model;
typedef pinocchio::DataTpl<double, 0, BenchJointCollection> Data;
typedef pinocchio::JointModelTpl<double, 0, BenchJointCollection> JointModel;
typedef Eigen::Map<const Eigen::Vector4d> In4;
typedef Eigen::Map<const Eigen::VectorXd> InX;
typedef Eigen::Matrix<double, 4, 4, Eigen::RowMajor> RowMajor4;
typedef Eigen::Matrix<double, 6, 4, Eigen::RowMajor> RowMajor64;

namespace {

// The robot on Pinocchio's side, the friction the generated side adds (fv, fc per joint) and the
// parameter vector of the generated side.
struct Peer
{
    Model model;
    pinocchio::FrameIndex tool = 0;
    std::vector<double> friction;
    std::vector<double> p;
};

std::vector<double> numbers(std::istringstream & line, int count, const std::string & what)
{
    std::vector<double> v(count);
    for (double & x : v)
        if (!(line >> x))
            throw std::runtime_error("model file: short line '" + what + "'");
    return v;
}

pinocchio::SE3 placement(const std::vector<double> & v, int at)
{
    Eigen::Matrix3d rotation;
    for (int k = 0; k < 9; ++k)
        rotation(k / 3, k % 3) = v[at + k];
    return pinocchio::SE3(rotation, Eigen::Vector3d(v[at + 9], v[at + 10], v[at + 11]));
}

JointModel joint_of_kind(const std::string & kind, const std::vector<double> & axis)
{
    if (kind == "RZ")
        return JointModel(pinocchio::JointModelRZ());
    if (kind == "PZ")
        return JointModel(pinocchio::JointModelPZ());
    if (kind == "RX")
        return JointModel(pinocchio::JointModelRX());
    if (kind == "RY")
        return JointModel(pinocchio::JointModelRY());
    if (kind == "RevoluteUnaligned")
        return JointModel(pinocchio::JointModelRevoluteUnaligned(axis[0], axis[1], axis[2]));
    if (kind == "PrismaticUnaligned")
        return JointModel(pinocchio::JointModelPrismaticUnaligned(axis[0], axis[1], axis[2]));
    throw std::runtime_error("model file: unsupported joint kind " + kind);
}

// Lines: joint KIND PARENT ax ay az R(9, row-major) t(3) | body m cx cy cz Ixx Ixy Ixz Iyy Iyz Izz |
// tool PARENT R(9) t(3) | armature a(nq) | friction fv1 fc1 ... (2 nq) | gravity gx gy gz |
// params p(np); '#' starts a comment. The model must have nq joints and np parameters.
Peer read_peer(const std::string & path, int nq, int np)
{
    std::ifstream file(path);
    if (!file)
        throw std::runtime_error("cannot open " + path);
    Peer peer;
    std::string text;
    pinocchio::JointIndex last = 0;
    while (std::getline(file, text)) {
        std::istringstream line(text);
        std::string key;
        if (!(line >> key) || key[0] == '#')
            continue;
        if (key == "joint") {
            std::string kind;
            int parent;
            line >> kind >> parent;
            const std::vector<double> v = numbers(line, 15, key);
            last = peer.model.addJoint(parent, joint_of_kind(kind, v), placement(v, 3), "joint" + std::to_string(parent + 1));
        } else if (key == "body") {
            const std::vector<double> v = numbers(line, 10, key);
            Eigen::Matrix3d inertia;
            inertia << v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9];
            peer.model.appendBodyToJoint(last, pinocchio::Inertia(v[0], Eigen::Vector3d(v[1], v[2], v[3]), inertia),
                                         pinocchio::SE3::Identity());
        } else if (key == "tool") {
            int parent;
            line >> parent;
            const std::vector<double> v = numbers(line, 12, key);
            peer.tool = peer.model.addFrame(pinocchio::Frame("tool", parent, placement(v, 0), pinocchio::OP_FRAME));
        } else if (key == "armature") {
            const std::vector<double> v = numbers(line, peer.model.nv, key);
            peer.model.armature = Eigen::Map<const Eigen::VectorXd>(v.data(), peer.model.nv);
        } else if (key == "friction") {
            peer.friction = numbers(line, 2 * peer.model.nv, key);
        } else if (key == "gravity") {
            const std::vector<double> v = numbers(line, 3, key);
            peer.model.gravity.linear(Eigen::Vector3d(v[0], v[1], v[2]));
        } else if (key == "params") {
            peer.p = numbers(line, np, key);
        } else {
            throw std::runtime_error("model file: unknown line '" + key + "'");
        }
    }
    if (peer.model.nq != nq || peer.model.nv != nq || static_cast<int>(peer.p.size()) != np || peer.tool == 0 ||
        static_cast<int>(peer.friction.size()) != 2 * nq)
        throw std::runtime_error("model file: expected " + std::to_string(nq) + " joints, a tool frame, their friction and " +
                                 std::to_string(np) + " params");
    return peer;
}

// The input rows of POOL: q, qd, qdd, tau, nq each.
struct Rows
{
    std::vector<double> q, qd, qdd, tau;
    int n = 0;
};

Rows read_rows(const std::string & path, int nq)
{
    std::ifstream file(path);
    if (!file)
        throw std::runtime_error("cannot open " + path);
    Rows rows;
    std::vector<double> row(4 * nq);
    while (file >> row[0]) {
        for (int k = 1; k < 4 * nq; ++k)
            if (!(file >> row[k]))
                throw std::runtime_error(path + ": a row needs " + std::to_string(4 * nq) + " numbers (q, qd, qdd, tau)");
        rows.q.insert(rows.q.end(), row.begin(), row.begin() + nq);
        rows.qd.insert(rows.qd.end(), row.begin() + nq, row.begin() + 2 * nq);
        rows.qdd.insert(rows.qdd.end(), row.begin() + 2 * nq, row.begin() + 3 * nq);
        rows.tau.insert(rows.tau.end(), row.begin() + 3 * nq, row.end());
        ++rows.n;
    }
    return rows;
}

// The input pool, its storage and the pose of each row by Pinocchio's forward kinematics (for the
// inverse kinematics, on the elbow branch of the row's own theta2).
struct Pool
{
    std::vector<double> q, qd, qdd, tau, pose;
    std::vector<int> elbow;
    std::vector<float> qf, qdf, qddf, outf;
    BenchPool c;
};

void read_pool(const std::string & path, const Peer & peer, Pool & pool)
{
    Rows rows = read_rows(path, 4);
    pool.q = std::move(rows.q);
    pool.qd = std::move(rows.qd);
    pool.qdd = std::move(rows.qdd);
    pool.tau = std::move(rows.tau);
    const int n = rows.n;
    Data data(peer.model);
    for (int i = 0; i < n; ++i) {
        pinocchio::forwardKinematics(peer.model, data, In4(&pool.q[4 * i]));
        const pinocchio::SE3 & tool = pinocchio::updateFramePlacement(peer.model, data, peer.tool);
        const Eigen::Matrix3d & r = tool.rotation();
        pool.pose.insert(pool.pose.end(), {tool.translation()[0], tool.translation()[1], tool.translation()[2],
                                           std::atan2(r(1, 0), r(0, 0))});
        pool.elbow.push_back(std::sin(pool.q[4 * i + 1]) >= 0.0 ? 1 : -1);
    }
    pool.qf.resize(4 * n);
    pool.qdf.resize(4 * n);
    pool.qddf.resize(4 * n);
    pool.outf.resize(4 * n);
    pool.c = BenchPool();
    pool.c.n = n;
    std::copy(peer.p.begin(), peer.p.end(), pool.c.p);
    pool.c.q = pool.q.data();
    pool.c.qd = pool.qd.data();
    pool.c.qdd = pool.qdd.data();
    pool.c.tau = pool.tau.data();
    pool.c.pose = pool.pose.data();
    pool.c.elbow = pool.elbow.data();
    pool.c.qf = pool.qf.data();
    pool.c.qdf = pool.qdf.data();
    pool.c.qddf = pool.qddf.data();
    pool.c.outf = pool.outf.data();
    bench_pool_derive(&pool.c);
}

double sign(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }

// fv qd + fc sign(qd): the friction of the generated code, which Pinocchio's dynamics leave out.
Eigen::VectorXd friction(const Peer & peer, const double * qd)
{
    const int nq = peer.model.nv;
    Eigen::VectorXd f(nq);
    for (int j = 0; j < nq; ++j)
        f[j] = peer.friction[2 * j] * qd[j] + peer.friction[2 * j + 1] * sign(qd[j]);
    return f;
}

typedef std::map<std::string, std::vector<std::vector<double>>> Results;

template <typename Derived>
std::vector<double> row_major(const Eigen::MatrixBase<Derived> & m)
{
    std::vector<double> v;
    for (int i = 0; i < m.rows(); ++i)
        for (int j = 0; j < m.cols(); ++j)
            v.push_back(m(i, j));
    return v;
}

void add_generated(const BenchPool & b, int i, Results & out)
{
    double v[24];
    bench_eval_inverse_dynamics(&b, i, v);
    out["gen.inverse_dynamics"].push_back(std::vector<double>(v, v + 4));
    bench_eval_mass_matrix(&b, i, v);
    out["gen.mass_matrix"].push_back(std::vector<double>(v, v + 16));
    bench_eval_forward_kinematics(&b, i, v);
    out["gen.forward_kinematics"].push_back(std::vector<double>(v, v + 16));
    bench_eval_jacobian(&b, i, v);
    out["gen.jacobian"].push_back(std::vector<double>(v, v + 24));
    bench_eval_nonlinear_effects(&b, i, v);
    out["gen.nonlinear_effects"].push_back(std::vector<double>(v, v + 4));
    v[4] = bench_eval_forward_dynamics(&b, i, v);
    out["gen.forward_dynamics"].push_back(std::vector<double>(v, v + 5));
    v[4] = bench_eval_inverse_kinematics(&b, i, v);
    out["gen.inverse_kinematics"].push_back(std::vector<double>(v, v + 5));
#if BENCH_HAVE_FLOAT
    bench_eval_inverse_dynamics_f(&b, i, v);
    out["gen.inverse_dynamics_f"].push_back(std::vector<double>(v, v + 4));
#endif
#if BENCH_HAVE_GROUPED
    bench_eval_inverse_dynamics_grouped(&b, i, v);
    out["gen.inverse_dynamics_grouped"].push_back(std::vector<double>(v, v + 4));
#endif
}

// Pinocchio's results in the generated code's layout: friction added to rnea and nonLinearEffects
// and taken off the joint forces given to aba; crba's upper triangle mirrored; the tool frame as a
// row-major homogeneous matrix.
void add_pinocchio(const Peer & peer, Data & data, const Pool & pool, int i, Results & out)
{
    const In4 q(&pool.q[4 * i]), qd(&pool.qd[4 * i]), qdd(&pool.qdd[4 * i]), tau(&pool.tau[4 * i]);
    const Eigen::Vector4d f = friction(peer, &pool.qd[4 * i]);
    const Eigen::Vector4d rnea = pinocchio::rnea(peer.model, data, q, qd, qdd);
    out["pin.rnea"].push_back(row_major(Eigen::Vector4d(rnea + f).transpose()));
    Eigen::MatrixXd m = pinocchio::crba(peer.model, data, q);
    m.triangularView<Eigen::StrictlyLower>() = m.transpose();
    out["pin.crba"].push_back(row_major(m));
    pinocchio::forwardKinematics(peer.model, data, q);
    out["pin.forward_kinematics"].push_back(row_major(pinocchio::updateFramePlacement(peer.model, data, peer.tool).toHomogeneousMatrix()));
    Data::Matrix6x jacobian = Data::Matrix6x::Zero(6, 4);
    pinocchio::computeFrameJacobian(peer.model, data, q, peer.tool, pinocchio::LOCAL_WORLD_ALIGNED, jacobian);
    out["pin.jacobian"].push_back(row_major(jacobian));
    const Eigen::Vector4d nle = pinocchio::nonLinearEffects(peer.model, data, q, qd);
    out["pin.nonlinear_effects"].push_back(row_major(Eigen::Vector4d(nle + f).transpose()));
    const Eigen::Vector4d ddq = pinocchio::aba(peer.model, data, q, qd, Eigen::Vector4d(tau - f));
    std::vector<double> aba = row_major(ddq.transpose());
    aba.push_back(0.0);
    out["pin.aba"].push_back(aba);
    std::vector<double> pose(pool.pose.begin() + 4 * i, pool.pose.begin() + 4 * i + 4);
    out["pin.pose"].push_back(pose);
    std::vector<double> joints(pool.q.begin() + 4 * i, pool.q.begin() + 4 * i + 4);
    joints.push_back(0.0);
    out["pool.q"].push_back(joints);
}

Results evaluate(const Peer & peer, const Pool & pool)
{
    Results out;
    Data data(peer.model);
    for (int i = 0; i < pool.c.n; ++i) {
        add_generated(pool.c, i, out);
        add_pinocchio(peer, data, pool, i, out);
    }
    return out;
}

// Largest |a - b| over the rows, each row scaled by max(1, |b|_inf); angles (theta1, theta2,
// theta4) compared modulo 2 pi where `angles` is set.
double mismatch(const std::vector<std::vector<double>> & a, const std::vector<std::vector<double>> & b, bool angles)
{
    double worst = 0.0;
    for (size_t i = 0; i < a.size(); ++i) {
        double scale = 1.0;
        for (double x : b[i])
            scale = std::max(scale, std::fabs(x));
        for (size_t k = 0; k < a[i].size(); ++k) {
            double d = a[i][k] - b[i][k];
            if (angles && k != 2 && k < 4)
                d = std::remainder(d, 2.0 * M_PI);
            worst = std::max(worst, std::fabs(d) / scale);
        }
    }
    return worst;
}

struct Check
{
    std::string generated, peer;
    double tolerance;
    bool angles;
};

std::vector<Check> checks()
{
    std::vector<Check> c = {{"gen.inverse_dynamics", "pin.rnea", 1e-9, false},
                            {"gen.mass_matrix", "pin.crba", 1e-9, false},
                            {"gen.forward_kinematics", "pin.forward_kinematics", 1e-9, false},
                            {"gen.jacobian", "pin.jacobian", 1e-9, false},
                            {"gen.nonlinear_effects", "pin.nonlinear_effects", 1e-9, false},
                            {"gen.forward_dynamics", "pin.aba", 1e-7, false},
                            {"gen.inverse_kinematics", "pool.q", 1e-7, true}};
#if BENCH_HAVE_FLOAT
    c.push_back({"gen.inverse_dynamics_f", "pin.rnea", 1e-4, false});
#endif
#if BENCH_HAVE_GROUPED
    c.push_back({"gen.inverse_dynamics_grouped", "pin.rnea", 1e-9, false});
#endif
    return c;
}

void print_results(const Results & results)
{
    for (const auto & entry : results)
        for (size_t i = 0; i < entry.second.size(); ++i) {
            std::printf("%s %zu", entry.first.c_str(), i);
            for (double x : entry.second[i])
                std::printf(" %.17g", x);
            std::printf("\n");
        }
}

struct Benchmark
{
    Benchmark(const std::string & name_, std::function<double(long)> run_) : name(name_), run(std::move(run_)) {}

    std::string name;
    std::function<double(long)> run;  // seconds for `passes` passes over the pool
    long passes = 1;
    std::vector<double> ns;           // per call, one entry per repetition
};

// A loop over n pool rows calling Pinocchio, its result copied into the row's output slot (`stride`
// values per row).
template <typename Call>
std::function<double(long)> pinocchio_loop(int n, int stride, double * out, Call call)
{
    return [n, stride, out, call](long passes) {
        const double t0 = bench_now();
        for (long r = 0; r < passes; ++r)
            for (int i = 0; i < n; ++i)
                call(i, out + stride * i);
        return bench_now() - t0;
    };
}

template <typename Call>
std::function<double(long)> pinocchio_loop(const Pool & pool, double * out, Call call)
{
    return pinocchio_loop(pool.c.n, BENCH_OUT_STRIDE, out, call);
}

std::function<double(long)> generated_loop(const Pool & pool, double * out, BenchLoop loop)
{
    return [&pool, out, loop](long passes) { return loop(&pool.c, passes, out); };
}

std::vector<Benchmark> benchmarks(const Peer & peer, Data & data, const Pool & pool, double * out)
{
    const Model & m = peer.model;
    const double *q = pool.c.q, *qd = pool.c.qd, *qdd = pool.c.qdd, *tau = pool.c.tau;
    const std::shared_ptr<Data::Matrix6x> jacobian = std::make_shared<Data::Matrix6x>(Data::Matrix6x::Zero(6, 4));
    const pinocchio::FrameIndex tool = peer.tool;
    std::vector<Benchmark> b = {
        {"gen.inverse_dynamics", generated_loop(pool, out, bench_inverse_dynamics)},
#if BENCH_HAVE_FLOAT
        {"gen.inverse_dynamics_f", generated_loop(pool, out, bench_inverse_dynamics_f)},
#endif
#if BENCH_HAVE_GROUPED
        {"gen.inverse_dynamics_grouped", generated_loop(pool, out, bench_inverse_dynamics_grouped)},
#endif
        {"gen.sincos_floor", generated_loop(pool, out, bench_sincos_floor)},
        {"gen.sincos_floor_f", generated_loop(pool, out, bench_sincos_floor_f)},
        {"gen.mass_matrix", generated_loop(pool, out, bench_mass_matrix)},
        {"gen.forward_kinematics", generated_loop(pool, out, bench_forward_kinematics)},
        {"gen.jacobian", generated_loop(pool, out, bench_jacobian)},
        {"gen.nonlinear_effects", generated_loop(pool, out, bench_nonlinear_effects)},
        {"gen.forward_dynamics", generated_loop(pool, out, bench_forward_dynamics)},
        {"gen.inverse_kinematics", generated_loop(pool, out, bench_inverse_kinematics)},
        {"pin.rnea", pinocchio_loop(pool, out, [&m, &data, q, qd, qdd](int i, double * o) {
             Eigen::Map<Eigen::Vector4d>{o} = pinocchio::rnea(m, data, In4(q + 4 * i), In4(qd + 4 * i), In4(qdd + 4 * i));
         })},
        {"pin.crba", pinocchio_loop(pool, out, [&m, &data, q](int i, double * o) {
             Eigen::Map<Eigen::Matrix4d>{o} = pinocchio::crba(m, data, In4(q + 4 * i));
         })},
        {"pin.forward_kinematics", pinocchio_loop(pool, out, [&m, &data, q, tool](int i, double * o) {
             pinocchio::forwardKinematics(m, data, In4(q + 4 * i));
             Eigen::Map<Eigen::Matrix4d>{o} = pinocchio::updateFramePlacement(m, data, tool).toHomogeneousMatrix();
         })},
        {"pin.jacobian", pinocchio_loop(pool, out, [&m, &data, q, tool, jacobian](int i, double * o) {
             pinocchio::computeFrameJacobian(m, data, In4(q + 4 * i), tool, pinocchio::LOCAL_WORLD_ALIGNED, *jacobian);
             Eigen::Map<RowMajor64>{o} = *jacobian;
         })},
        {"pin.nonlinear_effects", pinocchio_loop(pool, out, [&m, &data, q, qd](int i, double * o) {
             Eigen::Map<Eigen::Vector4d>{o} = pinocchio::nonLinearEffects(m, data, In4(q + 4 * i), In4(qd + 4 * i));
         })},
        {"pin.aba", pinocchio_loop(pool, out, [&m, &data, q, qd, tau](int i, double * o) {
             Eigen::Map<Eigen::Vector4d>{o} = pinocchio::aba(m, data, In4(q + 4 * i), In4(qd + 4 * i), In4(tau + 4 * i));
         })},
    };
    return b;
}

double median(std::vector<double> v, double at = 0.5)
{
    std::sort(v.begin(), v.end());
    const double x = at * (v.size() - 1);
    const size_t k = static_cast<size_t>(x);
    return k + 1 < v.size() ? v[k] + (x - k) * (v[k + 1] - v[k]) : v[k];
}

// Passes per repetition so that one repetition lasts about `ms` milliseconds; then `reps`
// repetitions, the benchmarks interleaved (in a rotating order) so that a slow spell of the machine
// spreads over all of them instead of one.
void measure(std::vector<Benchmark> & all, int n, int reps, double ms)
{
    for (Benchmark & b : all) {
        b.run(1);
        long passes = 1;
        double t = b.run(passes);
        while (t < 1e-3 * ms / 4 && passes < (1L << 30)) {
            passes *= 2;
            t = b.run(passes);
        }
        b.passes = std::max(1L, static_cast<long>(passes * (1e-3 * ms) / t));
    }
    for (int r = 0; r < reps; ++r)
        for (size_t k = 0; k < all.size(); ++k) {
            Benchmark & b = all[(k + r) % all.size()];
            b.ns.push_back(1e9 * b.run(b.passes) / (static_cast<double>(b.passes) * n));
        }
}

// The check of `all_checks` on `results` as JSON, then (when every pair agrees) the timings of
// `make_benchmarks`' loops, which write into `out`; `checksum_extra` is added to the checksum of
// `out`. Exit code 3, and nothing timed, on a mismatch.
int check_and_time(const Results & results, const std::vector<Check> & all_checks, int n, int reps, double ms,
                   const std::function<std::vector<Benchmark>(double *)> & make_benchmarks, size_t out_size,
                   const std::function<double()> & checksum_extra)
{
    std::printf("{\n  \"pool\": %d,\n  \"reps\": %d,\n  \"checks\": {", n, reps);
    bool ok = true;
    for (size_t k = 0; k < all_checks.size(); ++k) {
        const Check & c = all_checks[k];
        const double e = mismatch(results.at(c.generated), results.at(c.peer), c.angles);
        ok = ok && e <= c.tolerance;
        std::printf("%s\n    \"%s\": {\"against\": \"%s\", \"error\": %.3g, \"tolerance\": %.0e}", k ? "," : "",
                    c.generated.c_str(), c.peer.c_str(), e, c.tolerance);
    }
    std::printf("\n  },\n  \"checked\": %s", ok ? "true" : "false");
    if (!ok) {
        std::printf("\n}\n");
        return 3;
    }
    std::vector<double> out(out_size);
    std::vector<Benchmark> all = make_benchmarks(out.data());
    measure(all, n, reps, ms);
    double checksum = checksum_extra();
    for (double x : out)
        checksum += x;
    std::printf(",\n  \"checksum\": %.17g,\n  \"timings\": {", checksum);
    for (size_t k = 0; k < all.size(); ++k)
        std::printf("%s\n    \"%s\": {\"median_ns\": %.4g, \"q1_ns\": %.4g, \"q3_ns\": %.4g, \"calls_per_rep\": %ld}",
                    k ? "," : "", all[k].name.c_str(), median(all[k].ns), median(all[k].ns, 0.25),
                    median(all[k].ns, 0.75), all[k].passes * n);
    std::printf("\n  }\n}\n");
    return 0;
}

int time_all(const Peer & peer, const Pool & pool, int reps, double ms)
{
    const Results results = evaluate(peer, pool);
    Data data(peer.model);
    return check_and_time(
        results, checks(), pool.c.n, reps, ms,
        [&peer, &data, &pool](double * out) { return benchmarks(peer, data, pool, out); },
        static_cast<size_t>(BENCH_OUT_STRIDE) * pool.c.n, [&pool] {
            double sum = 0.0;
            for (float x : pool.outf)
                sum += x;
            return sum;
        });
}

// ---------------------------------------------------------------------------------------------
// every robot: NAME_inverse_dynamics and NAME_mass_matrix against rnea and crba, the derivatives
// against computeRNEADerivatives and computeABADerivatives, the base regressor against
// computeJointTorqueRegressor
// ---------------------------------------------------------------------------------------------

const BenchRobot & find_robot(const std::string & name)
{
    for (const BenchRobot * const * r = bench_robots; *r; ++r)
        if (name == (*r)->name)
            return **r;
    throw std::runtime_error("no robot " + name + " built in (see --robots)");
}

struct RobotPool
{
    Rows rows;
    BenchRobotPool c;
};

void read_robot_pool(const std::string & path, const BenchRobot & robot, const Peer & peer, RobotPool & pool)
{
    pool.rows = read_rows(path, robot.nq);
    pool.c = BenchRobotPool();
    pool.c.n = pool.rows.n;
    pool.c.p = peer.p.data();
    pool.c.q = pool.rows.q.data();
    pool.c.qd = pool.rows.qd.data();
    pool.c.qdd = pool.rows.qdd.data();
    pool.c.tau = pool.rows.tau.data();
}

// The viscous friction coefficients fv as a diagonal matrix: d/dqd of the friction the generated code
// adds (Coulomb's derivative is taken as 0, on both sides).
Eigen::MatrixXd viscous(const Peer & peer)
{
    const int nq = peer.model.nv;
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(nq, nq);
    for (int j = 0; j < nq; ++j)
        d(j, j) = peer.friction[2 * j];
    return d;
}

// Pinocchio's derivatives in the generated code's layout (row-major blocks, one after the other):
// computeRNEADerivatives' dtau_dq, dtau_dv + diag(fv); computeABADerivatives at tau - friction (so
// that it solves the generated forward dynamics' equation): ddq_dq, ddq_dv - Minv diag(fv) (the
// chain rule through the friction), Minv mirrored from its upper triangle, then 0 (the generated
// side's return code, NAME_OK).
void add_pinocchio_derivatives(const Peer & peer, Data & data, const InX & q, const InX & qd, const InX & qdd,
                               const InX & tau, const Eigen::MatrixXd & fv, Results & out)
{
    pinocchio::computeRNEADerivatives(peer.model, data, q, qd, qdd);
    std::vector<double> d = row_major(data.dtau_dq);
    const std::vector<double> dv = row_major(Eigen::MatrixXd(data.dtau_dv + fv));
    d.insert(d.end(), dv.begin(), dv.end());
    out["pin.rnea_derivatives"].push_back(d);
    const Eigen::VectorXd f = friction(peer, qd.data());
    pinocchio::computeABADerivatives(peer.model, data, q, qd, Eigen::VectorXd(tau - f));
    Eigen::MatrixXd minv = data.Minv;
    minv.triangularView<Eigen::StrictlyLower>() = minv.transpose();
    d = row_major(data.ddq_dq);
    const std::vector<double> ddv = row_major(Eigen::MatrixXd(data.ddq_dv - minv * fv));
    const std::vector<double> mi = row_major(minv);
    d.insert(d.end(), ddv.begin(), ddv.end());
    d.insert(d.end(), mi.begin(), mi.end());
    d.push_back(0.0);
    out["pin.aba_derivatives"].push_back(d);
}

// Pinocchio's dynamic parameters of every body (Inertia::toDynamicParameters: m, m c, the inertia
// about the joint frame's origin), joint after joint: the columns of computeJointTorqueRegressor.
Eigen::VectorXd dynamic_parameters(const Model & model)
{
    Eigen::VectorXd pi(10 * (model.njoints - 1));
    for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j)
        pi.segment<10>(10 * (j - 1)) = model.inertias[j].toDynamicParameters();
    return pi;
}

// The base regressor on both sides: the generated Y (nq x nb, row-major, "gen.regressor"), its base
// parameters (one row, "gen.base_parameters") and Y base ("gen.regressor_tau"); Pinocchio's
// computeJointTorqueRegressor (nq x 10 nq, row-major, "pin.joint_torque_regressor") and its product
// with the model's dynamic parameters plus the friction and armature terms it leaves out
// ("pin.regressor_tau"). Both products are checked against NAME_inverse_dynamics.
void add_regressors(const BenchRobot & robot, const Peer & peer, Data & data, const RobotPool & pool, int i,
                    const Eigen::VectorXd & base, const Eigen::VectorXd & pi, Results & out)
{
    const int nq = robot.nq, nb = robot.nb;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> y(nq, nb);
    robot.eval_regressor(&pool.c, i, y.data());
    out["gen.regressor"].push_back(row_major(y));
    out["gen.regressor_tau"].push_back(row_major(Eigen::VectorXd(y * base).transpose()));
    const InX q(pool.c.q + nq * i, nq), qd(pool.c.qd + nq * i, nq), qdd(pool.c.qdd + nq * i, nq);
    const Eigen::MatrixXd & regressor = pinocchio::computeJointTorqueRegressor(peer.model, data, q, qd, qdd);
    out["pin.joint_torque_regressor"].push_back(row_major(regressor));
    const Eigen::VectorXd tau = regressor * pi + friction(peer, pool.c.qd + nq * i) +
                                Eigen::VectorXd(peer.model.armature.cwiseProduct(qdd));
    out["pin.regressor_tau"].push_back(row_major(tau.transpose()));
}

// Forward dynamics and M^-1 on every side, each result followed by the generated side's return code
// (0 on the others): NAME_forward_dynamics against aba at tau - friction (so that it solves the same
// equation), NAME_mass_matrix_inverse against computeMinverse (its upper triangle mirrored), the
// CasADi ABA peer and its Jacobian (checked against computeABADerivatives). `d` is scratch of
// BENCH_ROBOT_SLOTS nq^2 + 1 doubles.
void add_forward_dynamics(const BenchRobot & robot, const Peer & peer, Data & data, const RobotPool & pool, int i,
                          std::vector<double> & d, Results & out)
{
    const int nq = robot.nq;
    const size_t nn = static_cast<size_t>(nq) * nq;
    if (robot.eval_forward_dynamics) {
        robot.eval_forward_dynamics(&pool.c, i, d.data());
        out["gen.forward_dynamics"].push_back(std::vector<double>(d.begin(), d.begin() + nq + 1));
        robot.eval_mass_matrix_inverse(&pool.c, i, d.data());
        out["gen.mass_matrix_inverse"].push_back(std::vector<double>(d.begin(), d.begin() + nn + 1));
    }
    if (robot.eval_casadi_forward_dynamics) {
        robot.eval_casadi_forward_dynamics(&pool.c, i, d.data());
        out["casadi.aba"].push_back(std::vector<double>(d.begin(), d.begin() + nq + 1));
    }
    if (robot.eval_casadi_forward_dynamics_derivatives) {
        robot.eval_casadi_forward_dynamics_derivatives(&pool.c, i, d.data());
        out["casadi.aba_derivatives"].push_back(std::vector<double>(d.begin(), d.begin() + 3 * nn + 1));
    }
    const InX q(pool.c.q + nq * i, nq), qd(pool.c.qd + nq * i, nq), tau(pool.c.tau + nq * i, nq);
    const Eigen::VectorXd f = friction(peer, qd.data());
    std::vector<double> qdd = row_major(Eigen::VectorXd(pinocchio::aba(peer.model, data, q, qd, Eigen::VectorXd(tau - f))).transpose());
    qdd.push_back(0.0);
    out["pin.aba"].push_back(qdd);
    Eigen::MatrixXd minv = pinocchio::computeMinverse(peer.model, data, q);
    minv.triangularView<Eigen::StrictlyLower>() = minv.transpose();
    std::vector<double> mi = row_major(minv);
    mi.push_back(0.0);
    out["pin.minverse"].push_back(mi);
}

// Both sides' results in the generated code's layout (friction added to rnea, crba's upper triangle
// mirrored), as for the SCARA.
Results evaluate_robot(const BenchRobot & robot, const Peer & peer, const RobotPool & pool)
{
    const int nq = robot.nq;
    Results out;
    Data data(peer.model);
    const Eigen::MatrixXd fv = viscous(peer);
    Eigen::VectorXd base(robot.nb);
    const Eigen::VectorXd pi = dynamic_parameters(peer.model);
    if (robot.eval_base_parameters) {
        robot.eval_base_parameters(&pool.c, 0, base.data());
        out["gen.base_parameters"].push_back(row_major(base.transpose()));
    }
    std::vector<double> v(static_cast<size_t>(nq) * nq), d(BENCH_ROBOT_SLOTS * static_cast<size_t>(nq) * nq + 1);
    for (int i = 0; i < pool.c.n; ++i) {
        robot.eval_inverse_dynamics(&pool.c, i, v.data());
        out["gen.inverse_dynamics"].push_back(std::vector<double>(v.begin(), v.begin() + nq));
        robot.eval_mass_matrix(&pool.c, i, v.data());
        out["gen.mass_matrix"].push_back(v);
        if (robot.eval_casadi_inverse_dynamics) {
            robot.eval_casadi_inverse_dynamics(&pool.c, i, v.data());
            out["casadi.rnea"].push_back(std::vector<double>(v.begin(), v.begin() + nq));
        }
        const size_t nn = static_cast<size_t>(nq) * nq;
        if (robot.eval_inverse_dynamics_derivatives) {
            robot.eval_inverse_dynamics_derivatives(&pool.c, i, d.data());
            out["gen.inverse_dynamics_derivatives"].push_back(std::vector<double>(d.begin(), d.begin() + 2 * nn));
            robot.eval_forward_dynamics_derivatives(&pool.c, i, d.data());
            out["gen.forward_dynamics_derivatives"].push_back(std::vector<double>(d.begin(), d.begin() + 3 * nn + 1));
        }
        if (robot.eval_casadi_inverse_dynamics_derivatives) {
            robot.eval_casadi_inverse_dynamics_derivatives(&pool.c, i, d.data());
            out["casadi.rnea_derivatives"].push_back(std::vector<double>(d.begin(), d.begin() + 2 * nn));
        }
        const InX q(pool.c.q + nq * i, nq), qd(pool.c.qd + nq * i, nq), qdd(pool.c.qdd + nq * i, nq);
        const Eigen::VectorXd tau = pinocchio::rnea(peer.model, data, q, qd, qdd) + friction(peer, pool.c.qd + nq * i);
        out["pin.rnea"].push_back(row_major(tau.transpose()));
        Eigen::MatrixXd m = pinocchio::crba(peer.model, data, q);
        m.triangularView<Eigen::StrictlyLower>() = m.transpose();
        out["pin.crba"].push_back(row_major(m));
        add_pinocchio_derivatives(peer, data, q, qd, qdd, InX(pool.c.tau + nq * i, nq), fv, out);
        if (robot.eval_regressor)
            add_regressors(robot, peer, data, pool, i, base, pi, out);
        add_forward_dynamics(robot, peer, data, pool, i, d, out);
    }
    return out;
}

// Output doubles per pool row of the per-robot loops: the widest of the derivatives'
// BENCH_ROBOT_SLOTS nq x nq, the generated regressor's nq x nb and Pinocchio's nq x 10 nq.
size_t robot_stride(const BenchRobot & robot)
{
    return static_cast<size_t>(robot.nq) * std::max({BENCH_ROBOT_SLOTS * robot.nq, robot.nb, 10 * robot.nq});
}

// The tolerance of the per-robot check: relative to max(1, |Pinocchio|) per row.
const double kRobotTolerance = 1e-10;
// ... of the forward dynamics derivatives, which go through a factorisation of M (forward dynamics,
// 1e-7 for the SCARA, is not in the per-robot mode)
const double kRobotSolveTolerance = 1e-9;

// Forward dynamics and M^-1: the generated functions, the CasADi ABA peer and its Jacobian, Pinocchio's
// aba (at tau, without the friction, as for the SCARA) and computeMinverse (Minv copied out).
void add_forward_benchmarks(const BenchRobot & robot, const Peer & peer, Data & data, const RobotPool & pool,
                            double * out, std::vector<Benchmark> & all)
{
    const Model & m = peer.model;
    const int nq = robot.nq, n = pool.c.n, stride = nq * nq;
    const double *q = pool.c.q, *qd = pool.c.qd, *tau = pool.c.tau;
    const BenchRobotPool * c = &pool.c;
    const BenchRobotLoop fd = robot.forward_dynamics, mi = robot.mass_matrix_inverse,
                         cas = robot.casadi_forward_dynamics, casd = robot.casadi_forward_dynamics_derivatives;
    if (fd) {
        all.push_back({"gen.forward_dynamics", [c, fd, out](long passes) { return fd(c, passes, out); }});
        all.push_back({"gen.mass_matrix_inverse", [c, mi, out](long passes) { return mi(c, passes, out); }});
    }
    if (cas)
        all.push_back({"casadi.aba", [c, cas, out](long passes) { return cas(c, passes, out); }});
    if (casd)
        all.push_back({"casadi.aba_derivatives", [c, casd, out](long passes) { return casd(c, passes, out); }});
    all.push_back({"pin.aba", pinocchio_loop(n, stride, out, [&m, &data, q, qd, tau, nq](int i, double * o) {
                       Eigen::Map<Eigen::VectorXd>{o, nq} =
                           pinocchio::aba(m, data, InX(q + nq * i, nq), InX(qd + nq * i, nq), InX(tau + nq * i, nq));
                   })});
    all.push_back({"pin.minverse", pinocchio_loop(n, stride, out, [&m, &data, q, nq](int i, double * o) {
                       pinocchio::computeMinverse(m, data, InX(q + nq * i, nq));
                       Eigen::Map<Eigen::MatrixXd>{o, nq, nq} = data.Minv;
                   })});
}

std::vector<Benchmark> robot_benchmarks(const BenchRobot & robot, const Peer & peer, Data & data,
                                        const RobotPool & pool, double * out)
{
    const Model & m = peer.model;
    const int nq = robot.nq, n = pool.c.n, stride = nq * nq, wide = BENCH_ROBOT_SLOTS * nq * nq;
    const double *q = pool.c.q, *qd = pool.c.qd, *qdd = pool.c.qdd, *tau = pool.c.tau;
    const BenchRobotPool * c = &pool.c;
    const BenchRobotLoop id = robot.inverse_dynamics, mm = robot.mass_matrix, cas = robot.casadi_inverse_dynamics;
    std::vector<Benchmark> out_benchmarks = {
        {"gen.inverse_dynamics", [c, id, out](long passes) { return id(c, passes, out); }},
        {"gen.mass_matrix", [c, mm, out](long passes) { return mm(c, passes, out); }},
        {"pin.rnea", pinocchio_loop(n, stride, out, [&m, &data, q, qd, qdd, nq](int i, double * o) {
             Eigen::Map<Eigen::VectorXd>{o, nq} =
                 pinocchio::rnea(m, data, InX(q + nq * i, nq), InX(qd + nq * i, nq), InX(qdd + nq * i, nq));
         })},
        {"pin.crba", pinocchio_loop(n, stride, out, [&m, &data, q, nq](int i, double * o) {
             Eigen::Map<Eigen::MatrixXd>{o, nq, nq} = pinocchio::crba(m, data, InX(q + nq * i, nq));
         })},
    };
    // the CasADi peer's C, timed in the same interleaved repetitions
    if (cas)
        out_benchmarks.push_back({"casadi.rnea", [c, cas, out](long passes) { return cas(c, passes, out); }});
    // the derivatives: Pinocchio's results copied out of its Data as rnea's and crba's are
    const BenchRobotLoop idd = robot.inverse_dynamics_derivatives, fdd = robot.forward_dynamics_derivatives,
                         casd = robot.casadi_inverse_dynamics_derivatives;
    if (idd) {
        out_benchmarks.push_back(
            {"gen.inverse_dynamics_derivatives", [c, idd, out](long passes) { return idd(c, passes, out); }});
        out_benchmarks.push_back(
            {"gen.forward_dynamics_derivatives", [c, fdd, out](long passes) { return fdd(c, passes, out); }});
    }
    if (casd)
        out_benchmarks.push_back(
            {"casadi.rnea_derivatives", [c, casd, out](long passes) { return casd(c, passes, out); }});
    // the base regressors: the generated Y (nq x nb) and Pinocchio's (nq x 10 nq) copied out of Data
    const BenchRobotLoop reg = robot.regressor;
    if (reg) {
        out_benchmarks.push_back({"gen.regressor", [c, reg, out](long passes) { return reg(c, passes, out); }});
        out_benchmarks.push_back({"pin.joint_torque_regressor",
                                  pinocchio_loop(n, 10 * nq * nq, out, [&m, &data, q, qd, qdd, nq](int i, double * o) {
                                      Eigen::Map<Eigen::MatrixXd>{o, nq, 10 * nq} = pinocchio::computeJointTorqueRegressor(
                                          m, data, InX(q + nq * i, nq), InX(qd + nq * i, nq), InX(qdd + nq * i, nq));
                                  })});
    }
    if (idd || casd) {
        out_benchmarks.push_back(
            {"pin.rnea_derivatives", pinocchio_loop(n, wide, out, [&m, &data, q, qd, qdd, nq](int i, double * o) {
                 pinocchio::computeRNEADerivatives(m, data, InX(q + nq * i, nq), InX(qd + nq * i, nq),
                                                   InX(qdd + nq * i, nq));
                 Eigen::Map<Eigen::MatrixXd>{o, nq, nq} = data.dtau_dq;
                 Eigen::Map<Eigen::MatrixXd>{o + nq * nq, nq, nq} = data.dtau_dv;
             })});
        out_benchmarks.push_back(
            {"pin.aba_derivatives", pinocchio_loop(n, wide, out, [&m, &data, q, qd, tau, nq](int i, double * o) {
                 pinocchio::computeABADerivatives(m, data, InX(q + nq * i, nq), InX(qd + nq * i, nq),
                                                  InX(tau + nq * i, nq));
                 Eigen::Map<Eigen::MatrixXd>{o, nq, nq} = data.ddq_dq;
                 Eigen::Map<Eigen::MatrixXd>{o + nq * nq, nq, nq} = data.ddq_dv;
                 Eigen::Map<Eigen::MatrixXd>{o + 2 * nq * nq, nq, nq} = data.Minv;
             })});
    }
    add_forward_benchmarks(robot, peer, data, pool, out, out_benchmarks);
    return out_benchmarks;
}

int robot_main(const std::string & name, const std::string & model_path, const std::string & pool_path,
               const std::string & mode, char ** rest, int nrest)
{
    const BenchRobot & robot = find_robot(name);
    const Peer peer = read_peer(model_path, robot.nq, robot.np);
    RobotPool pool;
    read_robot_pool(pool_path, robot, peer, pool);
    const Results results = evaluate_robot(robot, peer, pool);
    if (mode == "--check" && nrest == 0) {
        print_results(results);
        return 0;
    }
    if (mode != "--time" || nrest != 2)
        throw std::runtime_error("usage: scara_bench --robot NAME MODEL POOL --check | --time REPS MS");
    std::vector<Check> robot_checks = {{"gen.inverse_dynamics", "pin.rnea", kRobotTolerance, false},
                                       {"gen.mass_matrix", "pin.crba", kRobotTolerance, false}};
    if (robot.eval_casadi_inverse_dynamics)
        robot_checks.push_back({"casadi.rnea", "pin.rnea", kRobotTolerance, false});
    if (robot.eval_inverse_dynamics_derivatives) {
        robot_checks.push_back({"gen.inverse_dynamics_derivatives", "pin.rnea_derivatives", kRobotTolerance, false});
        robot_checks.push_back({"gen.forward_dynamics_derivatives", "pin.aba_derivatives", kRobotSolveTolerance, false});
    }
    if (robot.eval_casadi_inverse_dynamics_derivatives)
        robot_checks.push_back({"casadi.rnea_derivatives", "pin.rnea_derivatives", kRobotTolerance, false});
    if (robot.eval_forward_dynamics) {
        robot_checks.push_back({"gen.forward_dynamics", "pin.aba", kRobotSolveTolerance, false});
        robot_checks.push_back({"gen.mass_matrix_inverse", "pin.minverse", kRobotSolveTolerance, false});
    }
    if (robot.eval_casadi_forward_dynamics)
        robot_checks.push_back({"casadi.aba", "pin.aba", kRobotSolveTolerance, false});
    if (robot.eval_casadi_forward_dynamics_derivatives)
        robot_checks.push_back({"casadi.aba_derivatives", "pin.aba_derivatives", kRobotSolveTolerance, false});
    if (robot.eval_regressor) {
        // tau = Y base on both sides, against the generated inverse dynamics (itself checked against rnea)
        robot_checks.push_back({"gen.regressor_tau", "gen.inverse_dynamics", kRobotTolerance, false});
        robot_checks.push_back({"pin.regressor_tau", "gen.inverse_dynamics", kRobotTolerance, false});
    }
    Data data(peer.model);
    return check_and_time(
        results, robot_checks, pool.c.n, std::stoi(rest[0]), std::stod(rest[1]),
        [&robot, &peer, &data, &pool](double * out) { return robot_benchmarks(robot, peer, data, pool, out); },
        robot_stride(robot) * pool.c.n, [] { return 0.0; });
}

}  // namespace

int main(int argc, char ** argv)
{
    try {
        const std::string first = argc > 1 ? argv[1] : "";
        if (first == "--robots" && argc == 2) {
            for (const BenchRobot * const * r = bench_robots; *r; ++r)
                std::printf("%s %d %d\n", (*r)->name, (*r)->nq, (*r)->np);
            return 0;
        }
        if (first == "--robot" && argc >= 6)
            return robot_main(argv[2], argv[3], argv[4], argv[5], argv + 6, argc - 6);
        if (argc < 4)
            throw std::runtime_error("usage: scara_bench MODEL POOL --check | --time REPS MS\n"
                                     "       scara_bench --robot NAME MODEL POOL --check | --time REPS MS\n"
                                     "       scara_bench --robots");
        const Peer peer = read_peer(argv[1], SCARA_NQ, SCARA_NP);
        Pool pool;
        read_pool(argv[2], peer, pool);
        const std::string mode = argv[3];
        if (mode == "--check") {
            print_results(evaluate(peer, pool));
            return 0;
        }
        if (mode == "--time" && argc == 6)
            return time_all(peer, pool, std::stoi(argv[4]), std::stod(argv[5]));
        throw std::runtime_error("unknown mode " + mode);
    } catch (const std::exception & e) {
        std::fprintf(stderr, "scara_bench: %s\n", e.what());
        return 2;
    }
}
