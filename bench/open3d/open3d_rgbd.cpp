// open3d_rgbd: the Open3D peer of `terramap rgbd-map` for scripts/bench (issue 10).
//
// Frame-to-frame odometry over an RGB-D sequence in the Redwood/ICL layout (image/ or color/ *.jpg|png,
// depth/ *.png, 16-bit, --depth-scale units per metre), with Open3D 0.16's own readers and one of
//   hybrid: open3d::pipelines::odometry::ComputeRGBDOdometry with RGBDOdometryJacobianFromHybridTerm
//           and the default OdometryOption (iterations 20/10/5, depth_diff_max 0.03 m, depth 0-4 m),
//           RGB-D images from RGBDImage::CreateFromColorAndDepth (depth truncated at --depth-trunc),
//           initial guess the identity (as Open3D's reconstruction system does for adjacent frames);
//   icp:    point-to-plane ICP (RegistrationICP + TransformationEstimationPointToPlane, convergence
//           1e-6 / 1e-6 / 30 iterations) between clouds from PointCloud::CreateFromDepthImage,
//           VoxelDownSample(--voxel), normals by EstimateNormals(KDTreeSearchParamHybrid(2 voxels, 30)),
//           max correspondence distance --max-distance (3 voxels), initial guess the previous relative
//           motion (identity for the first pair).
// One thread: Open3D 0.16 has no SetNumberOfThreads; its CPU loops are OpenMP, so omp_set_num_threads(1)
// (and OMP_NUM_THREADS=1 from scripts/bench); the CPU/wall ratio printed shows what was used.
//
// Writes a TUM trajectory (stamp = frame index; tx ty tz qx qy qz qw; camera-to-world; first pose the
// identity). Timing per frame k >= 1 = preparing frame k (hybrid: the RGB-D image; icp: cloud, voxel
// grid, normals) + registering it to frame k-1; decoding the JPEG/PNG files is timed apart and NOT
// included. Prints stage medians, the per-frame median and mean, frames/s, path length, and the
// machine line as scripts/bench does.
#include <open3d/Open3D.h>
#include <omp.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
    std::string sequence, method, output;
    double voxel = 0.02;        // m, icp only, (0, 1]
    double maxDistance = -1.0;  // m, icp only; default 3 voxels
    double depthScale = 1000.0; // depth units per metre
    double depthTrunc = 3.0;    // m, Open3D's CreateFromColorAndDepth default
    double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
    bool haveIntrinsics = false;
    long frames = -1;  // use the first N frames only (-1: all)
};

[[noreturn]] void fail(const std::string& msg, int code = 1) {
    std::cerr << "open3d_rgbd: " << msg << "\n";
    std::exit(code);
}

double parseNumber(const std::string& flag, const std::string& s) {
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno != 0 || !std::isfinite(v) ||
        s.find_first_of("xXnNiI") != std::string::npos)
        fail(flag + ": not a number: '" + s + "'", 2);
    return v;
}

const char* kUsage =
    "usage: open3d_rgbd --sequence DIR --method hybrid|icp --intrinsics fx,fy,cx,cy --output traj.txt\n"
    "                   [--depth-scale 1000] [--depth-trunc 3.0] [--voxel 0.02] [--max-distance M]\n"
    "                   [--frames N]\n";

Args parseArgs(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        std::string f = argv[i];
        if (f == "--help" || f == "-h") {
            std::cout << kUsage;
            std::exit(0);
        }
        if (i + 1 >= argc) fail(f + ": missing value (or unknown flag)\n" + kUsage, 2);
        std::string v = argv[++i];
        if (f == "--sequence") a.sequence = v;
        else if (f == "--method") a.method = v;
        else if (f == "--output") a.output = v;
        else if (f == "--voxel") a.voxel = parseNumber(f, v);
        else if (f == "--max-distance") a.maxDistance = parseNumber(f, v);
        else if (f == "--depth-scale") a.depthScale = parseNumber(f, v);
        else if (f == "--depth-trunc") a.depthTrunc = parseNumber(f, v);
        else if (f == "--frames") a.frames = static_cast<long>(parseNumber(f, v));
        else if (f == "--intrinsics") {
            std::vector<double> k;
            std::stringstream ss(v);
            std::string item;
            while (std::getline(ss, item, ',')) k.push_back(parseNumber(f, item));
            if (k.size() != 4 || v.back() == ',') fail("--intrinsics: want fx,fy,cx,cy, got '" + v + "'", 2);
            a.fx = k[0]; a.fy = k[1]; a.cx = k[2]; a.cy = k[3];
            a.haveIntrinsics = true;
        } else fail("unknown flag " + f + "\n" + kUsage, 2);
    }
    if (a.sequence.empty() || a.output.empty() || !a.haveIntrinsics)
        fail(std::string("--sequence, --intrinsics and --output are required\n") + kUsage, 2);
    if (a.method != "hybrid" && a.method != "icp") fail("--method: want hybrid or icp, got '" + a.method + "'", 2);
    if (!(a.voxel > 0 && a.voxel <= 1)) fail("--voxel: want (0, 1] m", 2);
    if (a.maxDistance < 0) a.maxDistance = 3.0 * a.voxel;
    if (!(a.maxDistance > 0)) fail("--max-distance: want > 0 m", 2);
    if (!(a.depthScale > 0)) fail("--depth-scale: want > 0", 2);
    if (!(a.depthTrunc > 0)) fail("--depth-trunc: want > 0 m", 2);
    if (!(a.fx > 0 && a.fy > 0)) fail("--intrinsics: fx, fy must be > 0", 2);
    if (a.frames == 0 || a.frames < -1) fail("--frames: want >= 1", 2);
    return a;
}

std::vector<fs::path> listImages(const fs::path& dir) {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (e.is_regular_file() && (ext == ".jpg" || ext == ".jpeg" || ext == ".png")) out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::string machineLine() {
    struct utsname u {};
    uname(&u);
    cpu_set_t set;
    CPU_ZERO(&set);
    int cores = sched_getaffinity(0, sizeof(set), &set) == 0 ? CPU_COUNT(&set) : 0;
    std::string model, line;
    std::ifstream cpu("/proc/cpuinfo");
    while (std::getline(cpu, line))
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 1);
            model.erase(0, model.find_first_not_of(' '));
            break;
        }
    long memKb = 0;
    std::ifstream mem("/proc/meminfo");
    while (std::getline(mem, line))
        if (line.rfind("MemTotal:", 0) == 0) memKb = std::atol(line.substr(9).c_str());
    std::ostringstream s;
    s << "machine: " << u.sysname << " " << u.release << " " << u.machine << "; " << cores << " cores; " << model
      << "; " << memKb / (1024 * 1024) << " GiB";
    return s.str();
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double ms(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

double threadCpuMs() {
    struct timespec ts {};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double cpuSeconds() {
    struct rusage r {};
    getrusage(RUSAGE_SELF, &r);
    return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}

void readImage(const fs::path& p, open3d::geometry::Image& img) {
    if (!open3d::io::ReadImage(p.string(), img) || img.IsEmpty()) fail(p.string() + ": cannot read the image");
}

}  // namespace

int main(int argc, char** argv) {
    Args a = parseArgs(argc, argv);
    omp_set_num_threads(1);
    open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);

    fs::path seq(a.sequence);
    fs::path colorDir = fs::is_directory(seq / "image") ? seq / "image" : seq / "color";
    if (!fs::is_directory(colorDir)) fail(seq.string() + ": no image/ or color/ folder");
    if (!fs::is_directory(seq / "depth")) fail(seq.string() + ": no depth/ folder");
    std::vector<fs::path> colors = listImages(colorDir), depths = listImages(seq / "depth");
    if (colors.empty()) fail(colorDir.string() + ": no images");
    if (colors.size() != depths.size())
        fail(seq.string() + ": " + std::to_string(colors.size()) + " colour images but " +
             std::to_string(depths.size()) + " depth images");
    for (size_t i = 0; i < colors.size(); ++i)
        if (colors[i].stem() != depths[i].stem())
            fail(depths[i].string() + ": does not pair with " + colors[i].string());
    size_t n = a.frames > 0 ? std::min(colors.size(), static_cast<size_t>(a.frames)) : colors.size();

    std::cout << machineLine() << "\n";
    const bool hybrid = a.method == "hybrid";

    std::vector<Eigen::Matrix4d> poses(n, Eigen::Matrix4d::Identity());
    std::vector<double> tDecode, tPrep, tCloud, tVoxel, tNormals, tReg, tFrame, tFrameCpu;
    std::vector<double> points;  // icp: points after voxelisation
    std::vector<double> fitness, rmse;
    int failed = 0;
    int width = 0, height = 0;
    open3d::camera::PinholeCameraIntrinsic K;

    std::shared_ptr<open3d::geometry::RGBDImage> prevRgbd;
    std::shared_ptr<open3d::geometry::PointCloud> prevCloud;
    Eigen::Matrix4d lastMotion = Eigen::Matrix4d::Identity();
    const open3d::pipelines::odometry::RGBDOdometryJacobianFromHybridTerm hybridTerm;
    const open3d::pipelines::odometry::OdometryOption odoOption;  // Open3D's defaults
    const open3d::pipelines::registration::TransformationEstimationPointToPlane p2plane;
    const open3d::pipelines::registration::ICPConvergenceCriteria criteria;  // 1e-6, 1e-6, 30

    const double cpu0 = cpuSeconds();
    const auto wall0 = Clock::now();
    for (size_t k = 0; k < n; ++k) {
        auto t0 = Clock::now();
        open3d::geometry::Image color, depth;
        if (hybrid) readImage(colors[k], color);
        readImage(depths[k], depth);
        auto t1 = Clock::now();
        tDecode.push_back(ms(t0, t1));
        const double c1 = threadCpuMs();
        if (depth.num_of_channels_ != 1 || depth.bytes_per_channel_ != 2)
            fail(depths[k].string() + ": not a 16-bit one-channel depth image");
        if (k == 0) {
            width = depth.width_;
            height = depth.height_;
            K = open3d::camera::PinholeCameraIntrinsic(width, height, a.fx, a.fy, a.cx, a.cy);
        } else if (depth.width_ != width || depth.height_ != height) {
            fail(depths[k].string() + ": size differs from the first frame");
        }
        if (hybrid && (color.width_ != width || color.height_ != height))
            fail(colors[k].string() + ": colour size differs from its depth image");

        Eigen::Matrix4d rel = Eigen::Matrix4d::Identity();  // maps frame k into frame k-1
        if (hybrid) {
            auto rgbd = open3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, a.depthScale,
                                                                             a.depthTrunc, true);
            auto t2 = Clock::now();
            tPrep.push_back(ms(t1, t2));
            if (k > 0) {
                auto [ok, T, info] = open3d::pipelines::odometry::ComputeRGBDOdometry(
                    *rgbd, *prevRgbd, K, Eigen::Matrix4d::Identity(), hybridTerm, odoOption);
                (void)info;
                auto t3 = Clock::now();
                tReg.push_back(ms(t2, t3));
                tFrame.push_back(ms(t1, t3));
                tFrameCpu.push_back(threadCpuMs() - c1);
                if (ok) {
                    rel = T;
                } else {
                    ++failed;
                    rel = lastMotion;  // motion model when Open3D reports failure
                }
            }
            prevRgbd = rgbd;
        } else {
            auto cloud = open3d::geometry::PointCloud::CreateFromDepthImage(
                depth, K, Eigen::Matrix4d::Identity(), a.depthScale, a.depthTrunc);
            auto t2 = Clock::now();
            auto down = cloud->VoxelDownSample(a.voxel);
            auto t3 = Clock::now();
            down->EstimateNormals(open3d::geometry::KDTreeSearchParamHybrid(2.0 * a.voxel, 30));
            auto t4 = Clock::now();
            tCloud.push_back(ms(t1, t2));
            tVoxel.push_back(ms(t2, t3));
            tNormals.push_back(ms(t3, t4));
            tPrep.push_back(ms(t1, t4));
            points.push_back(static_cast<double>(down->points_.size()));
            if (k > 0) {
                auto r = open3d::pipelines::registration::RegistrationICP(*down, *prevCloud, a.maxDistance,
                                                                          lastMotion, p2plane, criteria);
                auto t5 = Clock::now();
                tReg.push_back(ms(t4, t5));
                tFrame.push_back(ms(t1, t5));
                tFrameCpu.push_back(threadCpuMs() - c1);
                fitness.push_back(r.fitness_);
                rmse.push_back(r.inlier_rmse_);
                if (r.fitness_ > 0) {
                    rel = r.transformation_;
                } else {
                    ++failed;
                    rel = lastMotion;
                }
            }
            prevCloud = down;
        }
        if (k > 0) {
            poses[k] = poses[k - 1] * rel;
            lastMotion = rel;
        }
    }
    const double wallS = std::chrono::duration<double>(Clock::now() - wall0).count();
    const double cpuS = cpuSeconds() - cpu0;

    // TUM trajectory, written beside the target and renamed into place.
    double path = 0;
    {
        fs::path out(a.output);
        fs::path tmp = out;
        tmp += ".tmp" + std::to_string(::getpid());
        std::ofstream f(tmp);
        if (!f) fail(a.output + ": cannot write");
        f.setf(std::ios::fixed);
        f.precision(9);
        for (size_t k = 0; k < n; ++k) {
            Eigen::Matrix3d R = poses[k].block<3, 3>(0, 0);
            Eigen::Quaterniond q(R);
            q.normalize();
            if (q.w() < 0) q.coeffs() *= -1.0;
            Eigen::Vector3d t = poses[k].block<3, 1>(0, 3);
            if (k > 0) path += (t - poses[k - 1].block<3, 1>(0, 3)).norm();
            f << k << " " << t.x() << " " << t.y() << " " << t.z() << " " << q.x() << " " << q.y() << " " << q.z()
              << " " << q.w() << "\n";
        }
        f.close();
        if (!f) fail(a.output + ": write failed");
        std::error_code ec;
        fs::rename(tmp, out, ec);
        if (ec) fail(a.output + ": " + ec.message());
    }

    const double med = median(tFrame), avg = mean(tFrame);
    char buf[1024];
    const char* tag = hybrid ? "open3d hybrid" : "open3d icp";
    if (hybrid) {
        std::snprintf(buf, sizeof buf,
                      "%s: stage medians ms: rgbd image %.1f, odometry %.1f (decode jpg+png %.1f, not included)",
                      tag, median(tPrep), median(tReg), median(tDecode));
    } else {
        std::snprintf(buf, sizeof buf,
                      "%s: stage medians ms: cloud %.1f, voxel %.1f, normals %.1f, icp %.1f (decode png %.1f, not "
                      "included); voxel %.3f m, max distance %.3f m, median %.0f points, fitness %.3f, rmse %.4f m",
                      tag, median(tCloud), median(tVoxel), median(tNormals), median(tReg), median(tDecode), a.voxel,
                      a.maxDistance, median(points), median(fitness), median(rmse));
    }
    std::cout << buf << "\n";
    std::snprintf(buf, sizeof buf,
                  "%s: %zu frames %dx%d, %zu pairs, ms/frame median %.1f mean %.1f (%s; main-thread CPU median "
                  "%.1f ms), %.2f frames/s, failed %d, path length %.3f m, %d OpenMP thread(s), process CPU/wall %.2f, "
                  "total %.1f s -> %s",
                  tag, n, width, height, tFrame.size(), med, avg,
                  hybrid ? "rgbd image + ComputeRGBDOdometry" : "cloud + voxel + normals + RegistrationICP",
                  median(tFrameCpu), med > 0 ? 1000.0 / med : 0.0, failed, path, omp_get_max_threads(), wallS > 0 ? cpuS / wallS : 0.0,
                  wallS, a.output.c_str());
    std::cout << buf << "\n";
    return 0;
}
