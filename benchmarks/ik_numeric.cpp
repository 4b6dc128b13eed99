// The generated NAME_inverse_kinematics_numeric against Pinocchio's damped least-squares loop (the
// classic example of its documentation: forwardKinematics, log6, computeJointJacobian, Jlog6, a
// damped 6x6 solve, integrate) in one process, on the same poses and seeds. Built and run by
// benchmarks/ik_numeric.py, which writes the input file:
//   ik_numeric_bench INPUT REPS [RESTARTS ITERATIONS]
// INPUT: line 1 "nq np rows"; nq joint lines "kind ax ay az R(9, row-major) t(3)" (kind R or P, the
// joint's placement in its parent and its axis); a tool line "R(9) t(3)" (the tool frame in the
// last joint's frame); the parameter vector p (np numbers); then rows of "T(16) q0(nq)".
// The generated solver takes at most ITERATIONS trial steps (default 100) and RESTARTS restarts
// (default 0). Prints JSON: per solver the median over REPS of the mean time per solve (ns), the
// converged count and the mean iterations; for the generated solver also the median of the single
// solves' times (ns, each solve timed alone in one more pass).
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/spatial.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

extern "C" {
#include BENCH_HEADER
}

namespace pin = pinocchio;

struct Row
{
    pin::SE3 joint_target;  // the last joint's pose for the tool's target
    double T[16];
    Eigen::VectorXd q0;
};

static pin::SE3 read_se3(std::istream &in)
{
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    for (int i = 0; i < 9; ++i) {
        in >> R(i / 3, i % 3);
    }
    in >> t(0) >> t(1) >> t(2);
    return pin::SE3(R, t);
}

// Pinocchio's example loop (doc/b-examples/i-inverse-kinematics.md), on the last joint; returns
// the iterations, or -1 when it did not converge within max_iterations.
static int pinocchio_dls(const pin::Model &model, pin::Data &data, const pin::SE3 &target, Eigen::VectorXd q,
                         double eps, int max_iterations, double dt, double damp, pin::Data::Matrix6x &J)
{
    const pin::JointIndex joint = model.njoints - 1;
    Eigen::VectorXd v(model.nv);
    for (int i = 0;; ++i) {
        pin::forwardKinematics(model, data, q);
        const pin::SE3 iMd = data.oMi[joint].actInv(target);
        const pin::Motion::Vector6 err = pin::log6(iMd).toVector();
        if (err.norm() < eps) {
            return i;
        }
        if (i >= max_iterations) {
            return -1;
        }
        pin::computeJointJacobian(model, data, q, joint, J);
        pin::Data::Matrix6 Jlog;
        pin::Jlog6(iMd.inverse(), Jlog);
        J = -Jlog * J;
        pin::Data::Matrix6 JJt;
        JJt.noalias() = J * J.transpose();
        JJt.diagonal().array() += damp;
        v.noalias() = -J.transpose() * JJt.ldlt().solve(err);
        q = pin::integrate(model, q, v * dt);
    }
}

int main(int argc, char **argv)
{
    if (argc != 3 && argc != 5) {
        std::fprintf(stderr, "usage: %s INPUT REPS [RESTARTS ITERATIONS]\n", argv[0]);
        return 2;
    }
    std::ifstream in(argv[1]);
    const int reps = std::stoi(argv[2]);
    const int restarts = argc == 5 ? std::stoi(argv[3]) : 0, iterations = argc == 5 ? std::stoi(argv[4]) : 100;
    int nq, np, rows;
    in >> nq >> np >> rows;
    if (nq != BENCH_NQ || np != BENCH_NP) {
        std::fprintf(stderr, "input is for nq %d, np %d; built for %d, %d\n", nq, np, BENCH_NQ, BENCH_NP);
        return 2;
    }
    pin::Model model;
    pin::JointIndex parent = 0;
    for (int j = 0; j < nq; ++j) {
        std::string kind;
        Eigen::Vector3d axis;
        in >> kind >> axis(0) >> axis(1) >> axis(2);
        const pin::SE3 placement = read_se3(in);
        const std::string name = "j" + std::to_string(j + 1);
        if (kind == "R") {
            parent = model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), placement, name);
        } else {
            parent = model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), placement, name);
        }
    }
    const pin::SE3 tool = read_se3(in);
    std::vector<double> p(np);
    for (double &x : p) {
        in >> x;
    }
    std::vector<Row> pool(rows);
    for (Row &row : pool) {
        for (double &x : row.T) {
            in >> x;
        }
        row.q0.resize(nq);
        for (int j = 0; j < nq; ++j) {
            in >> row.q0(j);
        }
        Eigen::Matrix4d M;
        for (int i = 0; i < 16; ++i) {
            M(i / 4, i % 4) = row.T[i];
        }
        row.joint_target = pin::SE3(M) * tool.inverse();
    }
    pin::Data data(model);
    pin::Data::Matrix6x J(6, model.nv);
    J.setZero();
    struct Solver
    {
        const char *name;
        double dt;
    };
    const Solver pinocchio_solvers[] = {{"pinocchio_dls_dt0.1", 0.1}, {"pinocchio_dls_dt1", 1.0}};
    std::printf("{");
    // the generated solver: NAME_inverse_kinematics_numeric(p, T, q0, 1e-10, ITERATIONS, RESTARTS, q)
    {
        std::vector<double> times;
        int converged = 0;
        double q[BENCH_NQ];
        for (int r = 0; r < reps; ++r) {
            converged = 0;
            const auto t0 = std::chrono::steady_clock::now();
            for (const Row &row : pool) {
                converged += BENCH_SOLVE(p.data(), row.T, row.q0.data(), 1e-10, iterations, restarts, q) == 0;
            }
            const auto t1 = std::chrono::steady_clock::now();
            times.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / rows);
        }
        std::sort(times.begin(), times.end());
        std::vector<double> single;  // each solve alone: its median is the typical solve, the mean includes the restarts
        for (const Row &row : pool) {
            const auto t0 = std::chrono::steady_clock::now();
            BENCH_SOLVE(p.data(), row.T, row.q0.data(), 1e-10, iterations, restarts, q);
            single.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count());
        }
        std::sort(single.begin(), single.end());
        std::printf("\"generated\": {\"ns\": %.1f, \"median_solve_ns\": %.1f, \"converged\": %d, \"rows\": %d, "
                    "\"restarts\": %d, \"max_iterations\": %d}",
                    times[times.size() / 2], single[single.size() / 2], converged, rows, restarts, iterations);
    }
    for (const Solver &solver : pinocchio_solvers) {
        std::vector<double> times;
        int converged = 0;
        long iterations = 0;
        for (int r = 0; r < reps; ++r) {
            converged = 0;
            iterations = 0;
            const auto t0 = std::chrono::steady_clock::now();
            for (const Row &row : pool) {
                const int it = pinocchio_dls(model, data, row.joint_target, row.q0, 1e-10, 1000, solver.dt, 1e-6, J);
                converged += it >= 0;
                iterations += it >= 0 ? it : 1000;
            }
            const auto t1 = std::chrono::steady_clock::now();
            times.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / rows);
        }
        std::sort(times.begin(), times.end());
        std::printf(", \"%s\": {\"ns\": %.1f, \"converged\": %d, \"mean_iterations\": %.1f}", solver.name,
                    times[times.size() / 2], converged, double(iterations) / rows);
    }
    std::printf("}\n");
    return 0;
}
