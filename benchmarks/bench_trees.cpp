// The tree robots' benchmark (`make bench-trees`, benchmarks/trees.py): one robot's generated
// inverse_dynamics, mass_matrix and forward_dynamics (bench_tree.c) against Pinocchio's rnea, crba
// and aba on the same model, in one process with the same flags, timed side by side (the
// repetitions of the loops interleaved, so that both sides see the same load); where it was built
// in, the CasADi peer's inverse dynamics (casadi_peer.textbook_tree_rnea) beside them.
//
//   bench_trees_NAME MODEL POOL REPS MS     check both sides on the whole pool, then time; prints JSON
//                                           (exit 3, nothing timed, when they disagree)
//
// MODEL (written by trees.py from pinocchio.buildModelFromUrdf, the free-flyer root included on a
// floating base): lines `joint KIND PARENT ax ay az R(9, row-major) t(3)`, `body m cx cy cz Ixx Ixy
// Ixz Iyy Iyz Izz`, `gravity gx gy gz`, `params p(np)`. POOL: one row per line, q (nq) v (nv) a (nv).
// Pinocchio is compiled here from its headers with its default joint collection.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_tree.h"

namespace {

typedef Eigen::Map<const Eigen::VectorXd> InX;

std::vector<double> numbers(std::istringstream & line, int count)
{
    std::vector<double> v(count);
    for (double & x : v)
        if (!(line >> x))
            throw std::runtime_error("model file: a short line");
    return v;
}

pinocchio::JointModel joint_of_kind(const std::string & kind, const std::vector<double> & v)
{
    using namespace pinocchio;
    if (kind == "FreeFlyer") return JointModel(JointModelFreeFlyer());
    if (kind == "RX") return JointModel(JointModelRX());
    if (kind == "RY") return JointModel(JointModelRY());
    if (kind == "RZ") return JointModel(JointModelRZ());
    if (kind == "PX") return JointModel(JointModelPX());
    if (kind == "PY") return JointModel(JointModelPY());
    if (kind == "PZ") return JointModel(JointModelPZ());
    if (kind == "RevoluteUnaligned") return JointModel(JointModelRevoluteUnaligned(v[0], v[1], v[2]));
    if (kind == "PrismaticUnaligned") return JointModel(JointModelPrismaticUnaligned(v[0], v[1], v[2]));
    throw std::runtime_error("model file: unsupported joint kind " + kind);
}

void read_model(const std::string & path, pinocchio::Model & model, std::vector<double> & p)
{
    std::ifstream file(path);
    if (!file)
        throw std::runtime_error("cannot open " + path);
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
            const std::vector<double> v = numbers(line, 15);
            Eigen::Matrix3d rotation;
            for (int k = 0; k < 9; ++k)
                rotation(k / 3, k % 3) = v[3 + k];
            last = model.addJoint(parent, joint_of_kind(kind, v),
                                  pinocchio::SE3(rotation, Eigen::Vector3d(v[12], v[13], v[14])),
                                  "joint" + std::to_string(model.njoints));
        } else if (key == "body") {
            const std::vector<double> v = numbers(line, 10);
            Eigen::Matrix3d inertia;
            inertia << v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9];
            model.appendBodyToJoint(last, pinocchio::Inertia(v[0], Eigen::Vector3d(v[1], v[2], v[3]), inertia),
                                    pinocchio::SE3::Identity());
        } else if (key == "gravity") {
            const std::vector<double> v = numbers(line, 3);
            model.gravity.linear(Eigen::Vector3d(v[0], v[1], v[2]));
        } else if (key == "params") {
            double x;
            while (line >> x)
                p.push_back(x);
        } else {
            throw std::runtime_error("model file: unknown line '" + key + "'");
        }
    }
}

struct Pool
{
    std::vector<double> q, v, a, tau;
    int n = 0;
};

Pool read_pool(const std::string & path, int nq, int nv)
{
    std::ifstream file(path);
    if (!file)
        throw std::runtime_error("cannot open " + path);
    Pool pool;
    std::vector<double> row(nq + 2 * nv);
    while (file >> row[0]) {
        for (size_t k = 1; k < row.size(); ++k)
            if (!(file >> row[k]))
                throw std::runtime_error(path + ": a short row");
        pool.q.insert(pool.q.end(), row.begin(), row.begin() + nq);
        pool.v.insert(pool.v.end(), row.begin() + nq, row.begin() + nq + nv);
        pool.a.insert(pool.a.end(), row.begin() + nq + nv, row.end());
        ++pool.n;
    }
    return pool;
}

double relative_error(const Eigen::VectorXd & got, const Eigen::VectorXd & ref)
{
    return (got - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
}

// The largest error over the pool of each generated function against Pinocchio:
// {inverse_dynamics vs rnea, mass_matrix vs crba (upper triangle mirrored), forward_dynamics vs aba,
// the CasADi peer vs rnea (0 without it)}
std::vector<double> check(const pinocchio::Model & model, pinocchio::Data & data, const BenchTreePool & c)
{
    const int nq = model.nq, nv = model.nv;
    std::vector<double> worst(4, 0.0);
    Eigen::VectorXd tau(nv), qdd(nv), peer(nv);
    Eigen::MatrixXd mass(nv, nv);
    for (int i = 0; i < c.n; ++i) {
        const InX q(c.q + i * nq, nq), v(c.v + i * nv, nv), a(c.a + i * nv, nv), force(c.tau + i * nv, nv);
        bench_tree_eval(&c, i, tau.data(), mass.data(), qdd.data(), c.tau + i * nv);
        mass.transposeInPlace();  // row-major from the generated code
        const Eigen::VectorXd rnea = pinocchio::rnea(model, data, q, v, a);
        Eigen::MatrixXd crba = pinocchio::crba(model, data, q);
        crba.triangularView<Eigen::StrictlyLower>() = crba.transpose().triangularView<Eigen::StrictlyLower>();
        const Eigen::VectorXd aba = pinocchio::aba(model, data, q, v, force);
        worst[0] = std::max(worst[0], relative_error(tau, rnea));
        worst[1] = std::max(worst[1], relative_error(Eigen::Map<Eigen::VectorXd>(mass.data(), nv * nv),
                                                     Eigen::Map<Eigen::VectorXd>(crba.data(), nv * nv)));
        worst[2] = std::max(worst[2], relative_error(qdd, aba));
        if (bench_tree_has_casadi) {
            bench_tree_casadi_eval(&c, i, peer.data());
            worst[3] = std::max(worst[3], relative_error(peer, rnea));
        }
    }
    return worst;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double pin_loop(int which, const pinocchio::Model & model, pinocchio::Data & data, const BenchTreePool & c, long passes,
                double & sink)
{
    const int nq = model.nq, nv = model.nv;
    const double t0 = now();
    for (long k = 0; k < passes; ++k)
        for (int i = 0; i < c.n; ++i) {
            const InX q(c.q + i * nq, nq), v(c.v + i * nv, nv);
            if (which == 0)
                sink += pinocchio::rnea(model, data, q, v, InX(c.a + i * nv, nv))[0];
            else if (which == 1)
                sink += pinocchio::crba(model, data, q)(0, nv - 1);
            else
                sink += pinocchio::aba(model, data, q, v, InX(c.tau + i * nv, nv))[0];
        }
    return now() - t0;
}

}  // namespace

int main(int argc, char ** argv)
{
    if (argc != 5) {
        std::fprintf(stderr, "usage: %s MODEL POOL REPS MS\n", argv[0]);
        return 2;
    }
    pinocchio::Model model;
    std::vector<double> p;
    read_model(argv[1], model, p);
    if (model.nq != bench_tree_nq || model.nv != bench_tree_nv) {
        std::fprintf(stderr, "model has nq %d nv %d, the generated code %d %d\n", model.nq, model.nv, bench_tree_nq,
                     bench_tree_nv);
        return 2;
    }
    pinocchio::Data data(model);
    Pool pool = read_pool(argv[2], model.nq, model.nv);
    const int nv = model.nv;
    pool.tau.resize(static_cast<size_t>(pool.n) * nv);
    for (int i = 0; i < pool.n; ++i)  // forward dynamics' joint forces: the rnea of the row, so aba gives back a
        Eigen::Map<Eigen::VectorXd>(&pool.tau[i * nv], nv) =
            pinocchio::rnea(model, data, InX(&pool.q[i * model.nq], model.nq), InX(&pool.v[i * nv], nv),
                            InX(&pool.a[i * nv], nv));
    const BenchTreePool c = {pool.n, p.data(), pool.q.data(), pool.v.data(), pool.a.data(), pool.tau.data()};
    const std::vector<double> errors = check(model, data, c);
    const double tolerance = 1e-9;
    const bool checked = *std::max_element(errors.begin(), errors.end()) <= tolerance;
    std::printf("{\"nq\": %d, \"nv\": %d, \"rows\": %d, \"tolerance\": %g, \"checked\": %s, \"errors\": "
                "{\"inverse_dynamics\": %.3g, \"mass_matrix\": %.3g, \"forward_dynamics\": %.3g, \"casadi\": %.3g}",
                model.nq, nv, pool.n, tolerance, checked ? "true" : "false", errors[0], errors[1], errors[2], errors[3]);
    if (!checked) {
        std::printf("}\n");
        return 3;
    }
    const int reps = std::atoi(argv[3]);
    const double ms = std::atof(argv[4]);
    std::vector<double> out(static_cast<size_t>(pool.n) * nv * nv);
    typedef double (*Loop)(const BenchTreePool *, long, double *);
    const Loop generated[4] = {bench_tree_inverse_dynamics, bench_tree_mass_matrix, bench_tree_forward_dynamics,
                               bench_tree_casadi_inverse_dynamics};
    const char * names[7] = {"gen.inverse_dynamics", "pin.rnea", "gen.mass_matrix", "pin.crba",
                             "gen.forward_dynamics", "pin.aba", "casadi.rnea"};
    const int loops = bench_tree_has_casadi ? 7 : 6;
    // loop f: the generated function f / 2 (even f), Pinocchio's f / 2 (odd f), the CasADi peer (f = 6)
    auto timed = [&](int f, long k, double & sink_) {
        return f % 2 == 0 ? generated[f / 2](&c, k, out.data()) : pin_loop(f / 2, model, data, c, k, sink_);
    };
    double sink = 0.0;
    std::vector<std::vector<double>> ns(loops);
    std::vector<long> passes(loops);
    for (int f = 0; f < loops; ++f) {  // passes per repetition: about MS milliseconds each
        long k = 1;
        while (timed(f, k, sink) <= 1e-3 * ms / 4 && k <= (1L << 20))
            k *= 2;
        passes[f] = k;
    }
    for (int r = 0; r < reps; ++r)
        for (int f = 0; f < loops; ++f)
            ns[f].push_back(1e9 * timed(f, passes[f], sink) / (static_cast<double>(passes[f]) * pool.n));
    std::printf(", \"median_ns\": {");
    for (int f = 0; f < loops; ++f) {
        std::sort(ns[f].begin(), ns[f].end());
        std::printf("%s\"%s\": %.2f", f ? ", " : "", names[f], ns[f][ns[f].size() / 2]);
    }
    double checksum = sink;
    for (double x : out)
        checksum += x;
    std::printf("}, \"checksum\": %.6g}\n", checksum);
    return 0;
}
