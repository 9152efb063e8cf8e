// CGAL constrained-Delaunay engine process for `tingrow-bench cdt` (built by bench/cdt.sh,
// never by cargo), beside the unconstrained adapter cgal_adapter.cpp and speaking the same
// protocol (bench/src/child.rs):
//   loads the point file (u64 n, then n pairs of f64) into std::vector<Point_2> and the
//   segment file (u64 k, then k pairs of u32 point indices) into std::vector<std::pair>,
//   prints "ready";
//   on "go": one timed call, Constrained_Delaunay_triangulation_2::insert_constraints(points,
//   indices) (the range insertion: spatially sorted points, then the constraints between
//   them), then prints "done <seconds> ...", keeping the triangulation alive;
//   on "dump <path>": writes its vertex table and finite faces (CCW) as a mesh file (u64 V, V
//   pairs of f64, u64 T, T triples of u32), prints "dumped";
//   on "exit" (or EOF): quits.
// The kernel is Exact_predicates_inexact_constructions_kernel and the intersection tag the
// default No_constraint_intersection_requiring_constructions_tag (the benchmark's segments do
// not cross). `cgal-cdt-adapter --version` prints "CGAL <version>|<compiler>".

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/version.h>

#include "adapter_io.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Constrained_Delaunay_triangulation_2<K> CDT;
typedef K::Point_2 Point;

static bool load_segments(const char* path, std::size_t n, std::vector<std::pair<std::size_t, std::size_t>>& segs) {
    FILE* f = std::fopen(path, "rb");
    if (!f) return false;
    std::uint64_t k = 0;
    if (std::fread(&k, 8, 1, f) != 1) {
        std::fclose(f);
        return false;
    }
    segs.reserve(k);
    for (std::uint64_t i = 0; i < k; ++i) {
        std::uint32_t ab[2];
        if (std::fread(ab, 4, 2, f) != 2 || ab[0] >= n || ab[1] >= n) {
            std::fclose(f);
            return false;
        }
        segs.emplace_back(ab[0], ab[1]);
    }
    std::fclose(f);
    return true;
}

int main(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "--version") {
        std::cout << "CGAL " << CGAL_VERSION_STR << "|g++ " << __VERSION__ << ", " << CGAL_BENCH_FLAGS << std::endl;
        return 0;
    }
    if (argc != 3) {
        std::cerr << "usage: cgal-cdt-adapter POINTS.pts SEGMENTS.seg | --version" << std::endl;
        return 2;
    }
    std::vector<Point> pts;
    if (!load_points(argv[1], pts)) {
        std::cout << "error cannot read point file " << argv[1] << std::endl;
        return 1;
    }
    std::vector<std::pair<std::size_t, std::size_t>> segs;
    if (!load_segments(argv[2], pts.size(), segs)) {
        std::cout << "error cannot read segment file " << argv[2] << std::endl;
        return 1;
    }
    std::cout << "ready" << std::endl;
    if (next_line() != "go") return 0;
    CDT cdt;
    auto t0 = std::chrono::steady_clock::now();
    if (segs.empty()) {
        cdt.insert(pts.begin(), pts.end());  // insert_constraints inserts nothing without segments
    } else {
        cdt.insert_constraints(pts.begin(), pts.end(), segs.begin(), segs.end());
    }
    auto t1 = std::chrono::steady_clock::now();
    double secs = std::chrono::duration<double>(t1 - t0).count();
    std::printf("done %.9f vertices=%zu triangles=%zu\n", secs, (std::size_t)cdt.number_of_vertices(),
                (std::size_t)cdt.number_of_faces());
    std::fflush(stdout);
    std::string cmd = next_line();
    if (cmd.rfind("dump ", 0) == 0) {
        if (dump(cdt, cmd.substr(5))) {
            std::cout << "dumped" << std::endl;
        } else {
            std::cout << "error cannot write " << cmd.substr(5) << std::endl;
        }
        next_line();
    }
    return 0;
}
