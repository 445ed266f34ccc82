/*
 * Embree 3 calibration of the rt crate's closest-hit benchmark (issue 3).
 *
 *   embree_bench ROOM.bin ROOM.t.bin [repeats]
 *
 * ROOM.bin (little-endian, written by rt/examples/dump_bench_rays.rs):
 *   u32 triangle count, u32 ray count, triangles as 9 f32, rays as origin 3 f32 + dir 3 f32.
 * ROOM.t.bin: one f32 per ray, our WideBvhCaster's closest-hit t (INFINITY for a miss).
 *
 * For each scene configuration (static scene; build quality MEDIUM, HIGH, and MEDIUM with
 * RTC_SCENE_FLAG_ROBUST) the driver traces all rays on this one thread with
 *   - rtcIntersect1 (single rays: the number to compare with ours),
 *   - rtcIntersect4/8/16 over consecutive rays (incoherent packets),
 *   - rtcIntersect1M over all rays (stream API, incoherent context flag),
 * timing the thread's CPU time (CLOCK_THREAD_CPUTIME_ID) and wall time (CLOCK_MONOTONIC),
 * best and median over `repeats` passes (default 5). It prints Mrays/s, hits, mean t and the
 * agreement with our t's: rays whose t differs by more than T_REL_TOL * max(1, t) among rays
 * both hit, and hit/miss mismatches.
 *
 * The BVH build may use Embree's worker threads (set EMBREE_CONFIG="threads=1" to forbid it);
 * the traversal is always this one thread.
 */
#include <embree3/rtcore.h>
#include <math.h>
#include <pmmintrin.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <xmmintrin.h>

/* The Embree 3 C headers declare plain structs. */
typedef struct RTCRayHit RTCRayHit;
typedef struct RTCRayHit4 RTCRayHit4;
typedef struct RTCRayHit8 RTCRayHit8;
typedef struct RTCRayHit16 RTCRayHit16;
typedef struct RTCIntersectContext RTCIntersectContext;

/* Agreement tolerance on t: |t_embree - t_ours| <= T_REL_TOL * max(1 m, t_ours). */
#define T_REL_TOL 1e-3
#define DEFAULT_REPEATS 5
#define MAX_REPEATS 64
/* Disagreeing rays listed per configuration. */
#define MAX_SHOWN 5

typedef struct {
    uint32_t ntri, nray;
    float *tri; /* 9 per triangle */
    float *ray; /* 6 per ray */
    float *t_ours;
} Input;

static void die(const char *msg, const char *arg) {
    fprintf(stderr, "embree_bench: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    exit(1);
}

static uint32_t get_u32(const unsigned char *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Reads `count` little-endian f32 from f into a fresh array (this host is little-endian x86). */
static float *read_f32s(FILE *f, size_t count, const char *path) {
    float *v = malloc(count * sizeof(float) + 16);
    if (!v) die("out of memory reading", path);
    if (fread(v, sizeof(float), count, f) != count) die("file too short", path);
    return v;
}

static Input read_input(const char *scene_path, const char *t_path) {
    Input in;
    unsigned char hdr[8];
    FILE *f = fopen(scene_path, "rb");
    if (!f) die("cannot open", scene_path);
    if (fread(hdr, 1, 8, f) != 8) die("no header in", scene_path);
    in.ntri = get_u32(hdr);
    in.nray = get_u32(hdr + 4);
    in.tri = read_f32s(f, (size_t)in.ntri * 9, scene_path);
    in.ray = read_f32s(f, (size_t)in.nray * 6, scene_path);
    if (fgetc(f) != EOF) die("trailing bytes in", scene_path);
    fclose(f);
    f = fopen(t_path, "rb");
    if (!f) die("cannot open", t_path);
    in.t_ours = read_f32s(f, in.nray, t_path);
    if (fgetc(f) != EOF) die("t file longer than the ray count", t_path);
    fclose(f);
    return in;
}

static double clock_s(clockid_t id) {
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void on_error(void *user, enum RTCError code, const char *str) {
    (void)user;
    fprintf(stderr, "embree error %d: %s\n", (int)code, str ? str : "");
    exit(1);
}

static RTCScene build_scene(RTCDevice dev, const Input *in, enum RTCBuildQuality q,
                            enum RTCSceneFlags flags, double *build_wall_s) {
    double w0 = clock_s(CLOCK_MONOTONIC);
    RTCScene scene = rtcNewScene(dev);
    rtcSetSceneFlags(scene, flags);
    rtcSetSceneBuildQuality(scene, q);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(g, q);
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       3 * sizeof(float), (size_t)in->ntri * 3);
    unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                            3 * sizeof(unsigned), in->ntri);
    memcpy(v, in->tri, (size_t)in->ntri * 9 * sizeof(float));
    for (unsigned i = 0; i < 3 * in->ntri; i++) idx[i] = i;
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    *build_wall_s = clock_s(CLOCK_MONOTONIC) - w0;
    return scene;
}

typedef enum { API_1, API_4, API_8, API_16, API_1M } Api;
static const char *api_name[] = {"rtcIntersect1 (single ray)", "rtcIntersect4 (packets)",
                                 "rtcIntersect8 (packets)", "rtcIntersect16 (packets)",
                                 "rtcIntersect1M (stream)"};

static inline void set_ray1(RTCRayHit *rh, const float *r) {
    rh->ray.org_x = r[0];
    rh->ray.org_y = r[1];
    rh->ray.org_z = r[2];
    rh->ray.dir_x = r[3];
    rh->ray.dir_y = r[4];
    rh->ray.dir_z = r[5];
    rh->ray.tnear = 0.0f;
    rh->ray.tfar = INFINITY;
    rh->ray.time = 0.0f;
    rh->ray.mask = 0xFFFFFFFFu;
    rh->ray.id = 0;
    rh->ray.flags = 0;
    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

/* Packet of width W over rays [first, first + n), n <= W; lanes beyond n are invalid. */
#define TRACE_PACKET(W)                                                                        \
    static void trace##W(RTCScene s, RTCIntersectContext *ctx, const float *rays, uint32_t first, \
                         uint32_t n, float *t_out) {                                           \
        RTCRayHit##W rh;                                                                       \
        int valid[W];                                                                          \
        for (uint32_t k = 0; k < W; k++) {                                                     \
            const float *r = rays + 6 * (size_t)(first + (k < n ? k : 0));                     \
            valid[k] = k < n ? -1 : 0;                                                         \
            rh.ray.org_x[k] = r[0];                                                            \
            rh.ray.org_y[k] = r[1];                                                            \
            rh.ray.org_z[k] = r[2];                                                            \
            rh.ray.dir_x[k] = r[3];                                                            \
            rh.ray.dir_y[k] = r[4];                                                            \
            rh.ray.dir_z[k] = r[5];                                                            \
            rh.ray.tnear[k] = 0.0f;                                                            \
            rh.ray.tfar[k] = INFINITY;                                                         \
            rh.ray.time[k] = 0.0f;                                                             \
            rh.ray.mask[k] = 0xFFFFFFFFu;                                                      \
            rh.ray.id[k] = k;                                                                  \
            rh.ray.flags[k] = 0;                                                               \
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;                                        \
            rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;                                     \
        }                                                                                      \
        rtcIntersect##W(valid, s, ctx, &rh);                                                   \
        for (uint32_t k = 0; k < n; k++)                                                       \
            t_out[first + k] =                                                                 \
                rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar[k] : INFINITY;       \
    }
TRACE_PACKET(4)
TRACE_PACKET(8)
TRACE_PACKET(16)

/* One pass of all rays through `api`; fills t_out. For the stream API `stream` is a scratch
 * array of nray RTCRayHit (filled inside the timed region, like the packets). */
static void trace_all(RTCScene s, Api api, const Input *in, float *t_out, RTCRayHit *stream) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (api != API_1) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    const uint32_t n = in->nray;
    switch (api) {
    case API_1:
        for (uint32_t i = 0; i < n; i++) {
            RTCRayHit rh;
            set_ray1(&rh, in->ray + 6 * (size_t)i);
            rtcIntersect1(s, &ctx, &rh);
            t_out[i] = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar : INFINITY;
        }
        break;
    case API_4:
        for (uint32_t i = 0; i < n; i += 4) trace4(s, &ctx, in->ray, i, n - i < 4 ? n - i : 4, t_out);
        break;
    case API_8:
        for (uint32_t i = 0; i < n; i += 8) trace8(s, &ctx, in->ray, i, n - i < 8 ? n - i : 8, t_out);
        break;
    case API_16:
        for (uint32_t i = 0; i < n; i += 16)
            trace16(s, &ctx, in->ray, i, n - i < 16 ? n - i : 16, t_out);
        break;
    case API_1M:
        for (uint32_t i = 0; i < n; i++) set_ray1(&stream[i], in->ray + 6 * (size_t)i);
        rtcIntersect1M(s, &ctx, stream, n, sizeof(RTCRayHit));
        for (uint32_t i = 0; i < n; i++)
            t_out[i] = stream[i].hit.geomID != RTC_INVALID_GEOMETRY_ID ? stream[i].ray.tfar : INFINITY;
        break;
    }
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void run_api(RTCScene s, Api api, const Input *in, int repeats, float *t_out,
                    RTCRayHit *stream) {
    double cpu[MAX_REPEATS], wall[MAX_REPEATS];
    for (int r = 0; r < repeats; r++) {
        double c0 = clock_s(CLOCK_THREAD_CPUTIME_ID), w0 = clock_s(CLOCK_MONOTONIC);
        trace_all(s, api, in, t_out, stream);
        cpu[r] = clock_s(CLOCK_THREAD_CPUTIME_ID) - c0;
        wall[r] = clock_s(CLOCK_MONOTONIC) - w0;
    }
    qsort(cpu, repeats, sizeof(double), cmp_double);
    qsort(wall, repeats, sizeof(double), cmp_double);
    /* Agreement with our caster, from the last pass. */
    uint64_t hits = 0, t_diff = 0, hit_miss = 0;
    double sum_t = 0.0, max_rel = 0.0;
    for (uint32_t i = 0; i < in->nray; i++) {
        float te = t_out[i], to = in->t_ours[i];
        int he = isfinite(te), ho = isfinite(to);
        if (he) {
            hits++;
            sum_t += te;
        }
        if (he != ho) {
            hit_miss++;
        } else if (he) {
            double scale = to > 1.0f ? to : 1.0;
            double rel = fabs((double)te - (double)to) / scale;
            if (rel > max_rel) max_rel = rel;
            if (rel > T_REL_TOL) t_diff++;
        }
    }
    double n = (double)in->nray;
    printf("  %-28s CPU %6.3f Mrays/s best, %6.3f median | wall %6.3f best, %6.3f median | "
           "%llu hits, mean t %.4f m | vs ours: %llu t-diffs > %.0e, %llu hit/miss, max rel %.2e\n",
           api_name[api], n / cpu[0] / 1e6, n / cpu[repeats / 2] / 1e6, n / wall[0] / 1e6,
           n / wall[repeats / 2] / 1e6, (unsigned long long)hits, sum_t / (hits ? hits : 1),
           (unsigned long long)t_diff, T_REL_TOL, (unsigned long long)hit_miss, max_rel);
    /* The first few disagreements, for the single-ray pass only. */
    int shown = 0;
    for (uint32_t i = 0; api == API_1 && i < in->nray && shown < MAX_SHOWN; i++) {
        float te = t_out[i], to = in->t_ours[i];
        double scale = to > 1.0f ? to : 1.0;
        int differ = isfinite(te) != isfinite(to) ||
                     (isfinite(te) && fabs((double)te - (double)to) / scale > T_REL_TOL);
        if (!differ) continue;
        const float *r = in->ray + 6 * (size_t)i;
        printf("    ray %u: origin (%.6f, %.6f, %.6f) dir (%.6f, %.6f, %.6f): Embree t %.6g, ours %.6g\n",
               i, r[0], r[1], r[2], r[3], r[4], r[5], te, to);
        shown++;
    }
    fflush(stdout);
}

int main(int argc, char **argv) {
    if (argc < 3) die("usage: embree_bench ROOM.bin ROOM.t.bin [repeats]", NULL);
    int repeats = argc > 3 ? atoi(argv[3]) : DEFAULT_REPEATS;
    if (repeats < 1 || repeats > MAX_REPEATS) die("repeats must be 1..64", argv[3]);
    /* Embree's recommendation: flush denormals to zero in the tracing thread. */
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);

    Input in = read_input(argv[1], argv[2]);
    uint64_t our_hits = 0;
    for (uint32_t i = 0; i < in.nray; i++) our_hits += isfinite(in.t_ours[i]) != 0;
    const char *cfg = getenv("EMBREE_CONFIG");
    RTCDevice dev = rtcNewDevice(cfg);
    if (!dev) die("rtcNewDevice failed", cfg);
    rtcSetDeviceErrorFunction(dev, on_error, NULL);
    printf("%s: %u triangles, %u rays, ours %llu hits; Embree %s, native ray4/8/16 %d/%d/%d, "
           "config \"%s\", %d passes each\n",
           argv[1], in.ntri, in.nray, (unsigned long long)our_hits, RTC_VERSION_STRING,
           (int)rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED),
           (int)rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED),
           (int)rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED),
           cfg ? cfg : "", repeats);

    float *t_out = malloc((size_t)in.nray * sizeof(float));
    RTCRayHit *stream = aligned_alloc(16, ((size_t)in.nray * sizeof(RTCRayHit) + 15) / 16 * 16);
    if (!t_out || !stream) die("out of memory", NULL);
    struct {
        const char *name;
        enum RTCBuildQuality q;
        enum RTCSceneFlags flags;
    } configs[] = {
        {"MEDIUM", RTC_BUILD_QUALITY_MEDIUM, RTC_SCENE_FLAG_NONE},
        {"HIGH", RTC_BUILD_QUALITY_HIGH, RTC_SCENE_FLAG_NONE},
        {"MEDIUM + ROBUST", RTC_BUILD_QUALITY_MEDIUM, RTC_SCENE_FLAG_ROBUST},
    };
    for (size_t c = 0; c < sizeof configs / sizeof configs[0]; c++) {
        double build_s;
        RTCScene s = build_scene(dev, &in, configs[c].q, configs[c].flags, &build_s);
        printf("build quality %s, static scene: build %.1f ms wall\n", configs[c].name,
               1e3 * build_s);
        for (int api = API_1; api <= API_1M; api++) run_api(s, (Api)api, &in, repeats, t_out, stream);
        rtcReleaseScene(s);
    }
    rtcReleaseDevice(dev);
    free(stream);
    free(t_out);
    free(in.tri);
    free(in.ray);
    free(in.t_ours);
    return 0;
}
