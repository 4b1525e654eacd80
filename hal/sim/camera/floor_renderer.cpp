#include "hal/sim/camera/floor_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace hal::sim::camera {

Eigen::Vector2d project(const PinholeRadtan& c, const Eigen::Vector3d& p) {
  return hal::kit::normalized_to_pixel(c, {p.x() / p.z(), p.y() / p.z()});
}

Eigen::Vector2d undistort_pixel(const PinholeRadtan& c, const Eigen::Vector2d& uv) {
  Eigen::Vector2d x((uv.x() - c.cu) / c.fu, (uv.y() - c.cv) / c.fv);
  hal::kit::pixel_to_normalized(c, uv, x);
  return x;
}

namespace {
cv::Mat power_of_two_crop(const cv::Mat& g) {
  auto p2 = [](int n) {
    int p = 1;
    while (p * 2 <= n) p *= 2;
    return p;
  };
  return g(cv::Rect(0, 0, p2(g.cols), p2(g.rows)));
}
}  // namespace

FloorTexture::FloorTexture(const cv::Mat& grey, double metres_per_texel) : texel_(metres_per_texel) {
  CV_Assert(grey.type() == CV_8UC1 && grey.cols >= 2 && grey.rows >= 2 && metres_per_texel > 0.0);
  cv::Mat base;
  power_of_two_crop(grey).convertTo(base, CV_32F);
  mips_.push_back(base);
  while (mips_.back().cols > 1 && mips_.back().rows > 1) {
    cv::Mat next;
    cv::pyrDown(mips_.back(), next, cv::Size(mips_.back().cols / 2, mips_.back().rows / 2), cv::BORDER_WRAP);
    mips_.push_back(next);
  }
}

float FloorTexture::bilinear(int level, double u, double v) const {
  const cv::Mat& m = mips_[static_cast<std::size_t>(level)];
  // Texel centres at integer + 0.5 in texel units.
  u -= 0.5;
  v -= 0.5;
  const double fu = std::floor(u), fv = std::floor(v);
  const float au = static_cast<float>(u - fu), av = static_cast<float>(v - fv);
  const int w = m.cols, h = m.rows;  // powers of two: wrap by mask
  const int i0 = static_cast<int>(static_cast<long long>(fu) & (w - 1));
  const int j0 = static_cast<int>(static_cast<long long>(fv) & (h - 1));
  const int i1 = (i0 + 1) & (w - 1), j1 = (j0 + 1) & (h - 1);
  const float* r0 = m.ptr<float>(j0);
  const float* r1 = m.ptr<float>(j1);
  const float top = r0[i0] + au * (r0[i1] - r0[i0]);
  const float bot = r1[i0] + au * (r1[i1] - r1[i0]);
  return top + av * (bot - top);
}

float FloorTexture::sample(double x, double y, double footprint_m) const {
  const double lod = std::log2(std::max(footprint_m / texel_, 1.0));
  const int max_level = static_cast<int>(mips_.size()) - 1;
  const double l = std::min(lod, static_cast<double>(max_level));
  const int l0 = static_cast<int>(std::floor(l));
  const int l1 = std::min(l0 + 1, max_level);
  const float a = static_cast<float>(l - l0);
  const double s0 = 1.0 / (texel_ * std::ldexp(1.0, l0));
  const float v0 = bilinear(l0, x * s0, y * s0);
  if (a <= 0.0f || l1 == l0) return v0;
  const double s1 = s0 * 0.5;
  return v0 + a * (bilinear(l1, x * s1, y * s1) - v0);
}

cv::Mat mirror_tile(const cv::Mat& g) {
  cv::Mat h, v, hv, top, bottom, out;
  cv::flip(g, h, 1);
  cv::flip(g, v, 0);
  cv::flip(g, hv, -1);
  cv::hconcat(g, h, top);
  cv::hconcat(v, hv, bottom);
  cv::vconcat(top, bottom, out);
  return out;
}

namespace {
// Smooth periodic value noise: random lattice values, bicubic-upscaled with wrap.
cv::Mat value_noise(int size, int cells, std::mt19937_64& rng) {
  cv::Mat lattice(cells, cells, CV_32F);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) lattice.at<float>(j, i) = u(rng);
  // Periodic upscale: pad by wrapping, resize, crop.
  cv::Mat padded;
  cv::copyMakeBorder(lattice, padded, 2, 2, 2, 2, cv::BORDER_WRAP);
  const double scale = static_cast<double>(size) / cells;
  cv::Mat big;
  cv::resize(padded, big, cv::Size(), scale, scale, cv::INTER_CUBIC);
  const int off = static_cast<int>(2 * scale);
  return big(cv::Rect(off, off, size, size)).clone();
}
}  // namespace

cv::Mat make_synthetic_texture(int size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat acc = cv::Mat::zeros(size, size, CV_32F);
  float amp = 40.0f;
  for (int cells = 4; cells <= size / 2; cells *= 2) {
    acc += amp * value_noise(size, cells, rng);
    amp *= 0.7f;
  }
  acc += 128.0f;
  // Blobs and strokes: corners for the tracker at every scale.
  std::uniform_int_distribution<int> pos(0, size - 1);
  std::uniform_int_distribution<int> rad(2, std::max(3, size / 40));
  std::uniform_int_distribution<int> grey(20, 235);
  const int n = size * size / 400;
  for (int k = 0; k < n; ++k) {
    const cv::Point c(pos(rng), pos(rng));
    const double g = grey(rng);
    if (k % 3 == 0) {
      cv::line(acc, c, cv::Point(c.x + rad(rng) * 3 - size / 40, c.y + rad(rng) * 3 - size / 40), cv::Scalar(g), 2,
               cv::LINE_AA);
    } else {
      cv::circle(acc, c, rad(rng), cv::Scalar(g), cv::FILLED, cv::LINE_AA);
    }
  }
  cv::Mat out;
  acc.convertTo(out, CV_8U);
  return out;
}

cv::Mat make_low_texture(int size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat acc = 3.0f * value_noise(size, 4, rng) + 120.0f;
  cv::Mat out;
  acc.convertTo(out, CV_8U);
  return out;
}

FloorRenderer::FloorRenderer(const PinholeRadtan& camera, std::shared_ptr<const FloorTexture> texture)
    : cam_(camera), tex_(std::move(texture)) {
  CV_Assert(cam_.width > 0 && cam_.height > 0 && cam_.fu > 0 && cam_.fv > 0 && tex_);
  rays_.resize(static_cast<std::size_t>(cam_.width) * static_cast<std::size_t>(cam_.height));
  vignette_.create(cam_.height, cam_.width, CV_32F);
  const double rc2 = std::pow(std::max(cam_.cu, cam_.width - cam_.cu), 2) + std::pow(std::max(cam_.cv, cam_.height - cam_.cv), 2);
  for (int v = 0; v < cam_.height; ++v) {
    for (int u = 0; u < cam_.width; ++u) {
      rays_[static_cast<std::size_t>(v) * static_cast<std::size_t>(cam_.width) + static_cast<std::size_t>(u)] =
          undistort_pixel(cam_, {u, v});
      vignette_.at<float>(v, u) = static_cast<float>(((u - cam_.cu) * (u - cam_.cu) + (v - cam_.cv) * (v - cam_.cv)) / rc2);
    }
  }
}

void FloorRenderer::render_radiance(const Eigen::Isometry3d& T_WC, cv::Mat& radiance) const {
  const int w = cam_.width, h = cam_.height;
  const Eigen::Matrix3d R = T_WC.linear();
  const Eigen::Vector3d C = T_WC.translation();
  // Floor points per pixel (NaN where the ray misses the floor), then the
  // texture sampled at each with the footprint from its neighbours.
  std::vector<Eigen::Vector2d> P(rays_.size());
  for (std::size_t k = 0; k < rays_.size(); ++k) {
    const Eigen::Vector3d d = R * Eigen::Vector3d(rays_[k].x(), rays_[k].y(), 1.0);
    if (d.z() < -1e-9 && C.z() > 0.0) {
      const double lambda = -C.z() / d.z();
      P[k] = {C.x() + lambda * d.x(), C.y() + lambda * d.y()};
    } else {
      P[k] = {std::nan(""), std::nan("")};
    }
  }
  radiance.create(h, w, CV_32F);
  for (int v = 0; v < h; ++v) {
    float* row = radiance.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      const Eigen::Vector2d& p = P[k];
      if (std::isnan(p.x())) {
        row[u] = 0.0f;
        continue;
      }
      const std::size_t ku = u + 1 < w ? k + 1 : k - 1;
      const std::size_t kv = v + 1 < h ? k + static_cast<std::size_t>(w) : k - static_cast<std::size_t>(w);
      double fp = 0.0;
      if (!std::isnan(P[ku].x())) fp = std::max(fp, (P[ku] - p).norm());
      if (!std::isnan(P[kv].x())) fp = std::max(fp, (P[kv] - p).norm());
      row[u] = tex_->sample(p.x(), p.y(), fp);
    }
  }
}

void FloorRenderer::render(const std::vector<Eigen::Isometry3d>& exposure, const SensorEffects& fx, cv::Mat& out) const {
  CV_Assert(!exposure.empty());
  cv::Mat acc, one;
  for (std::size_t i = 0; i < exposure.size(); ++i) {
    render_radiance(exposure[i], one);
    if (i == 0) {
      acc = one.clone();
    } else {
      acc += one;
    }
  }
  acc *= fx.gain / static_cast<double>(exposure.size());
  if (fx.vignetting > 0.0) {
    cv::Mat factor = 1.0 - fx.vignetting * vignette_;
    acc = acc.mul(factor);
  }
  if (fx.noise_sigma > 0.0) {
    std::mt19937_64 rng(fx.noise_seed);
    std::normal_distribution<float> n(0.0f, static_cast<float>(fx.noise_sigma));
    for (int v = 0; v < acc.rows; ++v) {
      float* row = acc.ptr<float>(v);
      for (int u = 0; u < acc.cols; ++u) row[u] += n(rng);
    }
  }
  acc.convertTo(out, CV_8U);  // rounds and saturates to 0..255
}

}  // namespace hal::sim::camera
