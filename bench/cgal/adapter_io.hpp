// The parts the CGAL engine processes of tingrow-bench share (cgal_adapter.cpp,
// cgal_cdt_adapter.cpp): the command lines of the protocol of bench/src/child.rs, the point
// file (u64 n, then n pairs of f64) and the mesh dump (u64 V, V pairs of f64, u64 T, T
// triples of u32, the finite faces CCW as CGAL stores them).
#pragma once

#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <unordered_map>
#include <vector>

static std::string next_line() {
    std::string line;
    if (!std::getline(std::cin, line)) return "exit";
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    return line;
}

template <class Point>
static bool load_points(const char* path, std::vector<Point>& pts) {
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

// Any CGAL 2-D triangulation (Delaunay or constrained Delaunay).
template <class Triangulation>
static bool dump(const Triangulation& dt, const std::string& path) {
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
