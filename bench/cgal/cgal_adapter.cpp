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

static std::string next_line() {
    std::string line;
    if (!std::getline(std::cin, line)) return "exit";
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    return line;
}

static bool load(const char* path, std::vector<Point>& pts) {
    FILE* f = std::fopen(path, "rb");
    if (!f) return false;
    std::uint64_t n = 0;
    if (std::fread(&n, 8, 1, f) != 1) {
        std::fclose(f);
        return false;
    }
    pts.reserve(n);
    double buf[2 * 4096];
    std::uint64_t left = n;
    while (left > 0) {
        std::size_t k = left < 4096 ? (std::size_t)left : 4096;
        if (std::fread(buf, 16, k, f) != k) {
            std::fclose(f);
            return false;
        }
        for (std::size_t i = 0; i < k; ++i) pts.emplace_back(buf[2 * i], buf[2 * i + 1]);
        left -= k;
    }
    std::fclose(f);
    return true;
}

static bool dump(const DT& dt, const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    std::unordered_map<const void*, std::uint32_t> index;
    index.reserve(dt.number_of_vertices());
    std::uint64_t nv = dt.number_of_vertices();
    std::fwrite(&nv, 8, 1, f);
    std::uint32_t next = 0;
    for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
        double xy[2] = {v->point().x(), v->point().y()};
        std::fwrite(xy, 8, 2, f);
        index[&*v] = next++;
    }
    std::uint64_t nt = dt.number_of_faces();
    std::fwrite(&nt, 8, 1, f);
    for (auto fc = dt.finite_faces_begin(); fc != dt.finite_faces_end(); ++fc) {
        std::uint32_t t[3] = {index[&*fc->vertex(0)], index[&*fc->vertex(1)], index[&*fc->vertex(2)]};
        std::fwrite(t, 4, 3, f);
    }
    return std::fclose(f) == 0;
}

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
    if (!load(argv[1], pts)) {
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
