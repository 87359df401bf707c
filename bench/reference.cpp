// A C++ yardstick for bench/bench_core.py; never shipped, never imported. Built twice: single
// thread (g++ -O2), and with OpenMP (g++ -O2 -fopenmp, threads from OMP_NUM_THREADS).
//
//   reference NX NY NZ GRID.raw OUTDIR [--trees]
//
// GRID.raw: NX*NY*NZ bytes, 1 = scene voxel, C order (z fastest). Writes OUTDIR/D.raw and
// OUTDIR/O.raw (uint16) and OUTDIR/F.raw (int64 flat parent index), and prints one JSON line
// with its own stage timings. Nothing outside the grid is scene (the paper's convention).
//
// Distance: the two-pass chamfer transform with the 3x3x3 chessboard mask (unit weights),
// exact for D∞. Opening and forest: the paper's Algorithm 1, with Algorithm 2 (dilateLine)
// written as in the paper, its deque kept in a plain array (pushes only at the back, so one
// line never needs more than N slots). With --trees it also counts the trees of the forest
// whose voxels are not 6-connected.
//
// The OpenMP build runs the lines of each pass of Algorithm 1 on all threads (they are
// independent, as the paper says). The chamfer's raster passes are not (each voxel reads the
// row before it), so that build computes D by the core's six plane sweeps instead
// (D[k] = min(D[k], min3x3(D[k-1]) + 1)), in groups on threads; the result is the same exact D.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

using i64 = long long;
using u16 = std::uint16_t;

static double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// ---- distance: two raster passes over the 26-neighbourhood --------------------------------
#ifndef _OPENMP
// The grid is padded by one voxel of "far" on every side so that the inner loop needs no
// bounds checks; each pass reads the 13 neighbours on its side of the raster order.
static void chamfer(const std::vector<unsigned char>& solid, std::vector<u16>& D, int nx, int ny, int nz) {
    const u16 FAR = 65534;  // FAR + 1 still fits; never beats a real distance
    const i64 py = nz + 2, px = (i64)(ny + 2) * py;
    std::vector<u16> P((i64)(nx + 2) * px, FAR);
    for (int x = 0; x < nx; ++x)
        for (int y = 0; y < ny; ++y)
            for (int z = 0; z < nz; ++z)
                P[(x + 1) * px + (y + 1) * py + z + 1] = solid[((i64)x * ny + y) * nz + z] ? 0 : FAR;
    i64 before[13];
    int k = 0;
    for (int dx = -1; dx <= 0; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz)
                if (dx < 0 || dy < 0 || (dy == 0 && dz < 0)) before[k++] = dx * px + dy * py + dz;
    for (int x = 1; x <= nx; ++x)
        for (int y = 1; y <= ny; ++y) {
            u16* row = &P[x * px + y * py];
            for (int z = 1; z <= nz; ++z) {
                u16* v = row + z;
                if (*v == 0) continue;
                u16 best = *v;
                for (int t = 0; t < 13; ++t) {
                    u16 d = v[before[t]] + 1;
                    if (d < best) best = d;
                }
                *v = best;
            }
        }
    for (int x = nx; x >= 1; --x)
        for (int y = ny; y >= 1; --y) {
            u16* row = &P[x * px + y * py];
            for (int z = nz; z >= 1; --z) {
                u16* v = row + z;
                if (*v == 0) continue;
                u16 best = *v;
                for (int t = 0; t < 13; ++t) {
                    u16 d = v[-before[t]] + 1;
                    if (d < best) best = d;
                }
                *v = best;
            }
        }
    for (int x = 0; x < nx; ++x)
        for (int y = 0; y < ny; ++y)
            for (int z = 0; z < nz; ++z) D[((i64)x * ny + y) * nz + z] = P[(x + 1) * px + (y + 1) * py + z + 1];
}

#endif

#ifdef _OPENMP
// ---- distance, OpenMP build: the six half-sweeps of the core, in groups on threads ------
// The sweep along axis a (stride sa, length na) relaxes plane k from plane k - step through
// its 3x3 neighbourhood in the two other axes (rows of stride sb, nb of them, each of nc
// contiguous voxels). Each of the
// six half-sweeps finds the distance to the scene voxels in one cone of directions, so groups
// of them run on their own copy of the map, each on one thread, with no barrier per plane
// (on a shared machine a barrier per plane waits for descheduled threads); the copies are
// then combined by their minimum, which is the exact D.
static void sweep(std::vector<u16>& D, i64 sa, int na, i64 sb, int nb, int nc, int step) {
    // Planes have contiguous rows (the c axis); a 3x3 minimum is a minimum of three rows,
    // then of three neighbours along the row, both loops the compiler vectorises.
    std::vector<u16> rm(nc);
    int first = step > 0 ? 1 : na - 2;
    for (int k = first; k >= 0 && k < na; k += step) {
        const u16* prev = &D[(i64)(k - step) * sa];
        u16* cur = &D[(i64)k * sa];
        for (int b = 0; b < nb; ++b) {
            const u16* p0 = prev + (i64)(b > 0 ? b - 1 : b) * sb;
            const u16* p1 = prev + (i64)b * sb;
            const u16* p2 = prev + (i64)(b < nb - 1 ? b + 1 : b) * sb;
            for (int c = 0; c < nc; ++c) {
                u16 m = p0[c] < p1[c] ? p0[c] : p1[c];
                rm[c] = m < p2[c] ? m : p2[c];
            }
            u16* x = cur + (i64)b * sb;
            if (nc == 1) {
                if (rm[0] + 1 < x[0]) x[0] = (u16)(rm[0] + 1);
                continue;
            }
            for (int c = 1; c < nc - 1; ++c) {
                u16 m = rm[c - 1] < rm[c] ? rm[c - 1] : rm[c];
                m = m < rm[c + 1] ? m : rm[c + 1];
                m = (u16)(m + 1);
                x[c] = m < x[c] ? m : x[c];
            }
            u16 m0 = (u16)((rm[0] < rm[1] ? rm[0] : rm[1]) + 1);
            u16 m1 = (u16)((rm[nc - 1] < rm[nc - 2] ? rm[nc - 1] : rm[nc - 2]) + 1);
            if (m0 < x[0]) x[0] = m0;
            if (m1 < x[nc - 1]) x[nc - 1] = m1;
        }
    }
}

static void plane_sweeps(const std::vector<unsigned char>& solid, std::vector<u16>& D, int nx, int ny, int nz) {
    const u16 FAR = 65534;
    const i64 sx = (i64)ny * nz, sy = nz, n = (i64)D.size();
    for (i64 v = 0; v < n; ++v) D[v] = solid[v] ? 0 : FAR;
    int groups = 1;
#ifdef _OPENMP
    groups = omp_get_max_threads() < 6 ? omp_get_max_threads() : 6;
#endif
    std::vector<std::vector<u16>> copies(groups - 1, D);
#pragma omp parallel for schedule(static, 1) num_threads(groups)
    for (int g = 0; g < groups; ++g) {
        std::vector<u16>& m = g == 0 ? D : copies[g - 1];
        for (int u = g; u < 6; u += groups) {  // half-sweep u: axis u % 3, forward for u < 3
            int axis = u % 3, step = u < 3 ? 1 : -1;
            if (axis == 0 && nx > 1) sweep(m, sx, nx, sy, ny, nz, step);
            if (axis == 1 && ny > 1) sweep(m, sy, ny, sx, nx, nz, step);
            if (axis == 2 && nz > 1) {  // planes across z are strided badly: sweep a transposed copy
                std::vector<u16> t(m.size());
                for (int x = 0; x < nx; ++x)
                    for (int y = 0; y < ny; ++y)
                        for (int z = 0; z < nz; ++z) t[((i64)z * nx + x) * ny + y] = m[x * sx + y * sy + z];
                sweep(t, (i64)nx * ny, nz, ny, nx, ny, step);
                for (int x = 0; x < nx; ++x)
                    for (int y = 0; y < ny; ++y)
                        for (int z = 0; z < nz; ++z) m[x * sx + y * sy + z] = t[((i64)z * nx + x) * ny + y];
            }
        }
    }
#pragma omp parallel for schedule(static)
    for (i64 v = 0; v < n; ++v)
        for (auto& c : copies)
            if (c[v] < D[v]) D[v] = c[v];
}

#endif

// ---- Algorithm 2 -------------------------------------------------------------------------
struct Ball {
    int index;
    int radius;
    i64 center;
    int end;
};

// dilateLine(R[N], C[N]) on the elements R[0], R[step], ..., R[(N-1)*step].
static void dilate_line(u16* R, i64* C, int N, int step, std::vector<Ball>& q) {
    int head = 0, tail = 0;  // the deque is q[head..tail)
    for (int i = 0; i < N; ++i) {
        u16& r = R[(i64)i * step];
        i64& c = C[(i64)i * step];
        Ball current{i, r, c, i + r};
        if (current.radius == 0) {
            head = tail = 0;
        } else if (head < tail && i == q[head].end) {
            ++head;
        }
        if (head == tail) {
            head = tail = 0;
            q[tail++] = current;
        } else {
            if (current.radius >= q[head].radius) {
                head = tail = 0;
                q[tail++] = current;
            } else {
                while (current.radius >= q[tail - 1].radius) --tail;
                if (q[tail - 1].end < current.end) q[tail++] = current;
            }
        }
        r = (u16)q[head].radius;
        c = q[head].center;
    }
}

// ---- Algorithm 1 -------------------------------------------------------------------------
static void opening_forest(std::vector<u16>& R, std::vector<i64>& C, int nx, int ny, int nz) {
    const i64 sy = nz, sx = (i64)ny * nz;
#pragma omp parallel for schedule(static)
    for (i64 v = 0; v < (i64)C.size(); ++v) C[v] = v;
    int nmax = nx > ny ? (nx > nz ? nx : nz) : (ny > nz ? ny : nz);
#pragma omp parallel
    {
        // Per thread: the deque and the line buffers.
        std::vector<Ball> q(nmax);
        std::vector<u16> lr(nmax);
        std::vector<i64> lc(nmax);
        // Lines along x and y are strided; each is copied into a contiguous buffer, dilated
        // forward then backward, and copied back. Lines along z are contiguous already.
        auto strided = [&](i64 base, i64 stride, int n) {
            for (int i = 0; i < n; ++i) { lr[i] = R[base + i * stride]; lc[i] = C[base + i * stride]; }
            dilate_line(lr.data(), lc.data(), n, 1, q);
            dilate_line(lr.data() + (n - 1), lc.data() + (n - 1), n, -1, q);
            for (int i = 0; i < n; ++i) { R[base + i * stride] = lr[i]; C[base + i * stride] = lc[i]; }
        };
#pragma omp for collapse(2) schedule(static)
        for (int y = 0; y < ny; ++y)
            for (int z = 0; z < nz; ++z) strided(y * sy + z, sx, nx);
#pragma omp for collapse(2) schedule(static)
        for (int x = 0; x < nx; ++x)
            for (int z = 0; z < nz; ++z) strided(x * sx + z, sy, ny);
#pragma omp for collapse(2) schedule(static)
        for (int x = 0; x < nx; ++x)
            for (int y = 0; y < ny; ++y) {
                i64 base = x * sx + y * sy;
                dilate_line(&R[base], &C[base], nz, 1, q);
                dilate_line(&R[base + nz - 1], &C[base + nz - 1], nz, -1, q);
            }
    }
}

// ---- trees that are not 6-connected ------------------------------------------------------
static void count_trees(const std::vector<unsigned char>& solid, const std::vector<i64>& F, int nx, int ny,
                        int nz, i64& roots, i64& disconnected, i64& extra_parts) {
    const i64 n = (i64)F.size(), sy = nz, sx = (i64)ny * nz;
    std::vector<i64> root(n, -1);
    std::vector<i64> path;
    for (i64 v = 0; v < n; ++v) {
        if (solid[v] || root[v] >= 0) continue;
        i64 u = v;
        path.clear();
        while (root[u] < 0 && F[u] != u) { path.push_back(u); u = F[u]; }
        i64 r = root[u] >= 0 ? root[u] : u;
        root[u] = r;
        for (i64 p : path) root[p] = r;
    }
    std::vector<int> parts(n, 0);  // 6-connected parts per root
    std::vector<char> seen(n, 0);
    std::vector<i64> stack;
    for (i64 v = 0; v < n; ++v) {
        if (solid[v] || seen[v]) continue;
        ++parts[root[v]];
        seen[v] = 1;
        stack.push_back(v);
        while (!stack.empty()) {
            i64 u = stack.back();
            stack.pop_back();
            int x = (int)(u / sx), y = (int)((u / sy) % ny), z = (int)(u % nz);
            i64 nb[6];
            int k = 0;
            if (x > 0) nb[k++] = u - sx;
            if (x < nx - 1) nb[k++] = u + sx;
            if (y > 0) nb[k++] = u - sy;
            if (y < ny - 1) nb[k++] = u + sy;
            if (z > 0) nb[k++] = u - 1;
            if (z < nz - 1) nb[k++] = u + 1;
            for (int t = 0; t < k; ++t) {
                i64 w = nb[t];
                if (!solid[w] && !seen[w] && root[w] == root[u]) { seen[w] = 1; stack.push_back(w); }
            }
        }
    }
    roots = disconnected = extra_parts = 0;
    for (i64 v = 0; v < n; ++v)
        if (parts[v] > 0) {
            ++roots;
            if (parts[v] > 1) { ++disconnected; extra_parts += parts[v] - 1; }
        }
}

template <class T>
static void write_raw(const std::string& path, const std::vector<T>& a) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(a.data(), sizeof(T), a.size(), f) != a.size()) { std::perror(path.c_str()); std::exit(1); }
    std::fclose(f);
}

int main(int argc, char** argv) {
    if (argc < 6) {
        std::fprintf(stderr, "usage: %s NX NY NZ GRID.raw OUTDIR [--trees]\n", argv[0]);
        return 2;
    }
    int nx = std::atoi(argv[1]), ny = std::atoi(argv[2]), nz = std::atoi(argv[3]);
    std::string out = argv[5];
    bool trees = argc > 6 && std::strcmp(argv[6], "--trees") == 0;
    i64 n = (i64)nx * ny * nz;
    std::vector<unsigned char> solid(n);
    FILE* f = std::fopen(argv[4], "rb");
    if (!f || std::fread(solid.data(), 1, n, f) != (size_t)n) { std::perror(argv[4]); return 1; }
    std::fclose(f);

    std::vector<u16> D(n);
    double t0 = now();
    std::clock_t c0 = std::clock();
#ifdef _OPENMP
    plane_sweeps(solid, D, nx, ny, nz);
    const int threads = omp_get_max_threads();
#else
    chamfer(solid, D, nx, ny, nz);
    const int threads = 1;
#endif
    double t1 = now();
    std::clock_t c1 = std::clock();
    std::vector<u16> R(D);
    std::vector<i64> C(n);
    opening_forest(R, C, nx, ny, nz);
    double t2 = now();
    std::clock_t c2 = std::clock();

    write_raw(out + "/D.raw", D);
    write_raw(out + "/O.raw", R);
    write_raw(out + "/F.raw", C);
    std::printf("{\"distance\": %.6f, \"opening\": %.6f, \"distance_cpu\": %.6f, \"opening_cpu\": %.6f, "
                "\"threads\": %d",
                t1 - t0, t2 - t1, double(c1 - c0) / CLOCKS_PER_SEC, double(c2 - c1) / CLOCKS_PER_SEC, threads);
    if (trees) {
        i64 roots, disc, extra;
        count_trees(solid, C, nx, ny, nz, roots, disc, extra);
        std::printf(", \"roots\": %lld, \"disconnected_trees\": %lld, \"extra_parts\": %lld", roots, disc, extra);
    }
    std::printf("}\n");
    return 0;
}
