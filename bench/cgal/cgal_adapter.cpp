// CGAL engine process for tingrow-bench (built by bench/run.sh, never by cargo).
//
// Speaks the protocol of bench/src/child.rs on stdin/stdout:
//   loads the point file (u64 n, then n pairs of f64) into std::vector<Point_2>, prints "ready";
//   on "go": one timed call, Delaunay_triangulation_2::insert(begin, end) (range insertion with
//   spatial sort), then prints "done <seconds> ...", keeping the triangulation alive;
//   on "dump <path>": writes its vertex table and its finite faces (CCW, as CGAL stores them)
//   as a mesh file (u64 V, V pairs of f64, u64 T, T triples of u32), prints "dumped";
//   on "exit" (or EOF): quits.
// `cgal-adapter --version` prints "CGAL <version>|<compiler>".

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/version.h>

#include "adapter_io.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <unordered_map>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Delaunay_triangulation_2<K> DT;
typedef K::Point_2 Point;

int main(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "--version") {
        std::cout << "CGAL " << CGAL_VERSION_STR << "|g++ " << __VERSION__ << ", " << CGAL_BENCH_FLAGS << std::endl;
        return 0;
    }
    if (argc != 2) {
        std::cerr << "usage: cgal-adapter POINTS.pts | --version" << std::endl;
        return 2;
    }
    std::vector<Point> pts;
    if (!load_points(argv[1], pts)) {
        std::cout << "error cannot read point file " << argv[1] << std::endl;
        return 1;
    }
    std::cout << "ready" << std::endl;
    if (next_line() != "go") return 0;
    DT dt;
    auto t0 = std::chrono::steady_clock::now();
    dt.insert(pts.begin(), pts.end());
    auto t1 = std::chrono::steady_clock::now();
    double secs = std::chrono::duration<double>(t1 - t0).count();
    std::printf("done %.9f vertices=%zu triangles=%zu\n", secs, (std::size_t)dt.number_of_vertices(),
                (std::size_t)dt.number_of_faces());
    std::fflush(stdout);
    std::string cmd = next_line();
    if (cmd.rfind("dump ", 0) == 0) {
        if (dump(dt, cmd.substr(5))) {
            std::cout << "dumped" << std::endl;
        } else {
            std::cout << "error cannot write " << cmd.substr(5) << std::endl;
        }
        next_line();
    }
    return 0;
}
