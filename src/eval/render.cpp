#include "rgnf/eval/render.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>

#include "eval/triangle_bvh.h"
#include "rgnf/errors.h"
#include "rgnf/eval/synth.h"
#include "rgnf/mesh/geometry.h"

namespace rgnf {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec3 a_col;
layout(location = 3) in float a_ao;
uniform mat4 u_mv;
uniform mat4 u_proj;
out vec3 v_pos;
out vec3 v_nrm;
out vec3 v_col;
out float v_ao;
void main() {
  vec4 p = u_mv * vec4(a_pos, 1.0);
  v_pos = p.xyz;
  v_nrm = mat3(u_mv) * a_nrm;  // u_mv is a rigid motion: its rotation transforms normals
  v_col = a_col;
  v_ao = a_ao;
  gl_Position = u_proj * p;
}
)";

// Lights are fixed to the camera (view space): a warm key from the upper left, a cool fill from the
// right, a rim from behind, and a sky/ground ambient term scaled by the ambient occlusion.
const char* kFragmentShader = R"(#version 330 core
in vec3 v_pos;
in vec3 v_nrm;
in vec3 v_col;
in float v_ao;
out vec4 o_color;
void main() {
  vec3 n = normalize(v_nrm);
  vec3 albedo = v_col;
  if (!gl_FrontFacing) { n = -n; albedo = albedo * vec3(0.35, 0.38, 0.55); }
  vec3 to_eye = normalize(-v_pos);
  vec3 key = normalize(vec3(-0.45, 0.65, 0.62));
  vec3 fill = normalize(vec3(0.75, 0.05, 0.55));
  vec3 rim = normalize(vec3(0.15, 0.55, -0.8));
  float hemi = 0.5 + 0.5 * n.y;
  vec3 ambient = mix(vec3(0.07, 0.07, 0.08), vec3(0.26, 0.27, 0.30), hemi) * v_ao;
  vec3 diffuse = vec3(1.0, 0.96, 0.90) * 0.85 * max(dot(n, key), 0.0)
               + vec3(0.70, 0.80, 1.00) * 0.25 * max(dot(n, fill), 0.0)
               + vec3(1.0) * 0.20 * max(dot(n, rim), 0.0);
  vec3 h = normalize(key + to_eye);
  float spec = 0.14 * pow(max(dot(n, h), 0.0), 40.0);
  vec3 c = albedo * (ambient + diffuse * mix(0.6, 1.0, v_ao)) + vec3(spec * v_ao);
  o_color = vec4(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
}
)";

double srgb_to_linear(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// Per-vertex ambient occlusion: the fraction of K cosine-distributed rays (a fixed Fibonacci
// pattern, so the result is deterministic) that hit the mesh within `radius`.
VectorXd ambient_occlusion(const TriMesh& mesh, const RowMatrixX3d& VN, double radius, double eps) {
  constexpr int kRays = 24;
  Eigen::Vector3d local[kRays];
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kRays; ++i) {
    const double r = std::sqrt((i + 0.5) / kRays), phi = golden * i;
    local[i] = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - r * r)));
  }
  const detail::TriangleBvh bvh(mesh.V, mesh.F);
  VectorXd ao = VectorXd::Ones(mesh.V.rows());
  tbb::parallel_for(tbb::blocked_range<Index>(0, mesh.V.rows(), 64), [&](const tbb::blocked_range<Index>& range) {
    for (Index v = range.begin(); v < range.end(); ++v) {
      const Eigen::Vector3d n = VN.row(v).transpose();
      if (n.squaredNorm() == 0.0) continue;
      const Eigen::Vector3d t1 = (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
      const Eigen::Vector3d t2 = n.cross(t1);
      const Eigen::Vector3d origin = mesh.V.row(v).transpose() + eps * n;
      int hits = 0;
      for (const auto& d : local) {
        const Eigen::Vector3d dir = d.x() * t1 + d.y() * t2 + d.z() * n;
        if (bvh.any_hit(origin, dir, 0.0, radius)) ++hits;
      }
      ao(v) = 1.0 - 0.85 * hits / static_cast<double>(kRays);
    }
  });
  return ao;
}

// Per-corner shading normals (row 3f + k for corner k of face f): the area-weighted mean of the
// normals of the corner vertex's faces that turn less than `crease_deg` from face f, so sharp edges
// stay sharp in smooth shading.
RowMatrixX3d crease_normals(const TriMesh& mesh, const RowMatrixX3d& FN, double crease_deg) {
  const Index nf = mesh.F.rows(), nv = mesh.V.rows();
  const VectorXd A = face_areas(mesh);
  std::vector<Index> ptr(static_cast<size_t>(nv) + 1, 0);
  for (Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ++ptr[static_cast<size_t>(mesh.F(f, k)) + 1];
  for (Index v = 0; v < nv; ++v) ptr[static_cast<size_t>(v) + 1] += ptr[static_cast<size_t>(v)];
  std::vector<std::int32_t> faces(static_cast<size_t>(ptr.back()));
  std::vector<Index> fill(ptr.begin(), ptr.end() - 1);
  for (Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) faces[static_cast<size_t>(fill[static_cast<size_t>(mesh.F(f, k))]++)] = static_cast<std::int32_t>(f);
  const double cos_crease = std::cos(crease_deg * kDegToRad);
  RowMatrixX3d CN(3 * nf, 3);
  tbb::parallel_for(tbb::blocked_range<Index>(0, nf, 1024), [&](const tbb::blocked_range<Index>& range) {
    for (Index f = range.begin(); f < range.end(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const auto v = static_cast<size_t>(mesh.F(f, k));
        Eigen::RowVector3d n = Eigen::RowVector3d::Zero();
        for (Index i = ptr[v]; i < ptr[v + 1]; ++i) {
          const auto g = faces[static_cast<size_t>(i)];
          if (FN.row(g).dot(FN.row(f)) >= cos_crease) n += A(g) * FN.row(g);
        }
        const double len = n.norm();
        CN.row(3 * f + k) = len > 0.0 ? Eigen::RowVector3d(n / len) : Eigen::RowVector3d(FN.row(f));
      }
    }
  });
  return CN;
}

Eigen::Matrix4f look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, Eigen::Vector3d up) {
  const Eigen::Vector3d f = (target - eye).normalized();
  if (std::abs(f.dot(up)) > 0.999) up = Eigen::Vector3d(0, 0, f.y() > 0 ? 1 : -1);
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m.cast<float>();
}

Eigen::Matrix4f perspective(double fovy_rad, double aspect, double znear, double zfar) {
  const double f = 1.0 / std::tan(fovy_rad / 2.0);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (zfar + znear) / (znear - zfar);
  m(2, 3) = 2.0 * zfar * znear / (znear - zfar);
  m(3, 2) = -1.0;
  return m.cast<float>();
}

GLuint compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(s, sizeof(log) - 1, nullptr, log);
    throw Error(std::string("render_mesh: shader compilation failed: ") + log);
  }
  return s;
}

std::mutex& gl_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

RenderView parse_view(std::string_view text) {
  const std::string t(text);
  if (t == "front") return {0, 0};
  if (t == "back") return {180, 0};
  if (t == "left") return {-90, 0};
  if (t == "right") return {90, 0};
  if (t == "top") return {0, 89.9};
  if (t == "bottom") return {0, -89.9};
  if (t == "iso") return {};
  double az = 0, el = 0;
  char tail = 0;
  if (std::sscanf(t.c_str(), "%lf,%lf%c", &az, &el, &tail) == 2 && std::isfinite(az) && std::isfinite(el) &&
      std::abs(el) <= 90.0) {
    return {az, std::clamp(el, -89.9, 89.9)};
  }
  throw InvalidInputError("render: bad view '" + t +
                          "' (expected front, back, left, right, top, bottom, iso or AZ,EL in degrees with |EL| <= 90)");
}

RenderFrame frame_of(const TriMesh& mesh) {
  const BoundingBox box = bounding_box(mesh.V);
  RenderFrame f;
  f.center = (0.5 * (box.min + box.max)).transpose();
  // The sphere about the box centre through the farthest vertex: tighter than the box's own.
  double r2 = 0.0;
  for (Index v = 0; v < mesh.V.rows(); ++v) r2 = std::max(r2, (mesh.V.row(v).transpose() - f.center).squaredNorm());
  f.radius = std::max(std::sqrt(r2), 1e-12);
  return f;
}

void RenderOptions::validate() const {
  auto bad = [](const std::string& what) { throw InvalidInputError("render: " + what); };
  if (width < 16 || height < 16 || width > 8192 || height > 8192) bad("size must be within 16..8192 pixels per side");
  if (supersample < 1 || supersample > 4) bad("supersample must be in [1, 4]");
  if (static_cast<long long>(width) * supersample > 16384 || static_cast<long long>(height) * supersample > 16384)
    bad("size times supersample must stay within 16384 pixels per side");
  if (!(zoom > 0.05 && zoom < 100.0)) bad("zoom must be in (0.05, 100)");
  if (!(ao_radius_rel > 0.0 && std::isfinite(ao_radius_rel))) bad("ao_radius_rel must be > 0");
  if (!(crease_angle_deg >= 0.0 && crease_angle_deg <= 180.0)) bad("crease_angle_deg must be in [0, 180]");
  if (!std::isfinite(view.azimuth_deg) || !(std::abs(view.elevation_deg) <= 90.0)) bad("view elevation must be within [-90, 90]");
  if (frame && !(frame->radius > 0.0 && frame->center.allFinite())) bad("frame radius must be > 0");
}

Eigen::Vector3d blue_to_red(double t) {
  static const double stops[5][3] = {
      {0.12, 0.22, 0.85}, {0.10, 0.72, 0.95}, {0.30, 0.82, 0.35}, {0.97, 0.88, 0.20}, {0.88, 0.12, 0.08}};
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 1.0;
  const double x = t * 4.0;
  const int i = std::min(3, static_cast<int>(x));
  const double w = x - i;
  return Eigen::Vector3d((1 - w) * stops[i][0] + w * stops[i + 1][0], (1 - w) * stops[i][1] + w * stops[i + 1][1],
                         (1 - w) * stops[i][2] + w * stops[i + 1][2]);
}

RowMatrixX3d angle_colors(const VectorXd& angles, double max_deg) {
  if (!(max_deg > 0.0)) throw InvalidInputError("angle_colors: max_deg must be > 0");
  RowMatrixX3d C(angles.size(), 3);
  for (Index i = 0; i < angles.size(); ++i) C.row(i) = blue_to_red(angles(i) / max_deg).transpose();
  return C;
}

RowMatrixX3d highlight_colors(Index nf, const std::vector<std::int32_t>& faces, const Eigen::Vector3d& base,
                              const Eigen::Vector3d& highlight) {
  RowMatrixX3d C = base.transpose().replicate(nf, 1);
  for (const auto f : faces)
    if (f >= 0 && f < nf) C.row(f) = highlight.transpose();
  return C;
}

void draw_color_bar(Image& image, const std::string& min_label, const std::string& max_label) {
  const int scale = std::max(1, image.height / 300);
  const int bar_w = std::min(image.width / 3, 240 * scale), bar_h = 6 * scale;
  const int x0 = 10 * scale, y0 = image.height - 10 * scale - bar_h - text_height(scale) - 3 * scale;
  for (int x = 0; x < bar_w; ++x) {
    const Eigen::Vector3d c = blue_to_red(static_cast<double>(x) / (bar_w - 1));
    fill_rect(image, x0 + x, y0, 1, bar_h,
              {static_cast<std::uint8_t>(std::lround(255 * c.x())), static_cast<std::uint8_t>(std::lround(255 * c.y())),
               static_cast<std::uint8_t>(std::lround(255 * c.z())), 255});
  }
  const Rgba8 ink{40, 40, 45, 255};
  draw_text(image, x0, y0 + bar_h + 3 * scale, min_label, scale, ink);
  draw_text(image, x0 + bar_w - text_width(max_label, scale), y0 + bar_h + 3 * scale, max_label, scale, ink);
}

Image render_mesh(const TriMesh& mesh, const RenderOptions& options, const RowMatrixX3d* face_colors) {
  check_mesh(mesh, "render_mesh");
  options.validate();
  const Index nf = mesh.F.rows();
  if (face_colors && (face_colors->rows() != nf || !face_colors->allFinite()))
    throw InvalidInputError("render_mesh: face_colors must be #F by 3 finite values");
  if (nf > 20'000'000) throw InvalidInputError("render_mesh: more than 20 million faces");

  // --- geometry on the CPU: normals, occlusion, one vertex record per face corner ---
  const RowMatrixX3d FN = face_normals(mesh);
  const RowMatrixX3d VN = area_weighted_vertex_normals(mesh);
  const RowMatrixX3d CN = options.shading == Shading::kSmooth ? crease_normals(mesh, FN, options.crease_angle_deg)
                                                             : RowMatrixX3d();
  const double le = mean_edge_length(mesh);
  const RenderFrame frame = options.frame ? *options.frame : frame_of(mesh);
  VectorXd ao = VectorXd::Ones(mesh.V.rows());
  if (options.ambient_occlusion && le > 0.0) {
    ao = ambient_occlusion(mesh, VN, std::min(options.ao_radius_rel * le, 0.25 * frame.radius), 1e-3 * le);
  }
  const Eigen::Vector3d base_lin(srgb_to_linear(options.base_color.x()), srgb_to_linear(options.base_color.y()),
                                 srgb_to_linear(options.base_color.z()));
  std::vector<float> vbo(static_cast<size_t>(nf) * 3 * 10);
  for (Index f = 0; f < nf; ++f) {
    Eigen::Vector3d col = base_lin;
    if (face_colors) {
      for (int k = 0; k < 3; ++k) col[k] = srgb_to_linear((*face_colors)(f, k));
    }
    for (int k = 0; k < 3; ++k) {
      const auto v = mesh.F(f, k);
      float* rec = &vbo[(static_cast<size_t>(f) * 3 + k) * 10];
      const Eigen::RowVector3d n = options.shading == Shading::kFlat ? FN.row(f) : CN.row(3 * f + k);
      for (int c = 0; c < 3; ++c) {
        rec[c] = static_cast<float>(mesh.V(v, c) - frame.center[c]);
        rec[3 + c] = static_cast<float>(n[c]);
        rec[6 + c] = static_cast<float>(col[c]);
      }
      rec[9] = static_cast<float>(ao(v));
    }
  }

  // --- camera: the frame's bounding sphere fits the narrower field of view ---
  const int ss = options.supersample;
  const int W = options.width * ss, H = options.height * ss;
  const double aspect = static_cast<double>(options.width) / options.height;
  const double fovy = 30.0 * kDegToRad;
  const double fov_min = std::min(fovy, 2.0 * std::atan(std::tan(fovy / 2.0) * aspect));
  const double dist = frame.radius * 1.04 / std::sin(fov_min / 2.0) / options.zoom;
  const double az = options.view.azimuth_deg * kDegToRad, el = options.view.elevation_deg * kDegToRad;
  const Eigen::Vector3d dir(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
  const Eigen::Matrix4f mv = look_at(dir * dist, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  const double znear = std::max(dist - 1.5 * frame.radius, 1e-3 * dist), zfar = dist + 1.5 * frame.radius;
  const Eigen::Matrix4f proj = perspective(fovy, aspect, znear, zfar);

  // --- OpenGL through OSMesa: one context per call, serialised ---
  std::vector<std::uint8_t> buffer(static_cast<size_t>(W) * H * 4);
  {
    std::lock_guard<std::mutex> lock(gl_mutex());
    const int attribs[] = {OSMESA_FORMAT,        OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS,    0,           OSMESA_PROFILE,    OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx) throw Error("render_mesh: cannot create an OSMesa OpenGL 3.3 core context");
    struct Guard {
      OSMesaContext c;
      ~Guard() { OSMesaDestroyContext(c); }
    } guard{ctx};
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, W, H))
      throw Error("render_mesh: OSMesaMakeCurrent failed for " + std::to_string(W) + "x" + std::to_string(H));
    OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 = top, as in Image

    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader), fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    const GLuint prog = glCreateProgram();
    glAttachShader(prog, vs);
    glAttachShader(prog, fs);
    glLinkProgram(prog);
    GLint ok = 0;
    glGetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (!ok) throw Error("render_mesh: shader program does not link");
    GLuint vao = 0, buf = 0;
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &buf);
    glBindBuffer(GL_ARRAY_BUFFER, buf);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vbo.size() * sizeof(float)), vbo.data(), GL_STATIC_DRAW);
    const GLsizei stride = 10 * sizeof(float);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(9 * sizeof(float)));

    glViewport(0, 0, W, H);
    glClearColor(0, 0, 0, 0);
    glClearDepth(1.0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(prog);
    glUniformMatrix4fv(glGetUniformLocation(prog, "u_mv"), 1, GL_FALSE, mv.data());
    glUniformMatrix4fv(glGetUniformLocation(prog, "u_proj"), 1, GL_FALSE, proj.data());
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(nf * 3));
    glFinish();
    const GLenum err = glGetError();
    glDeleteBuffers(1, &buf);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(prog);
    glDeleteShader(vs);
    glDeleteShader(fs);
    if (err != GL_NO_ERROR) throw Error("render_mesh: OpenGL error " + std::to_string(err));
  }

  // --- box filter down, composite the coverage over a soft vertical gradient ---
  Image out(options.width, options.height);
  const double inv = 1.0 / (ss * ss * 255.0);
  for (int y = 0; y < options.height; ++y) {
    const double g = static_cast<double>(y) / std::max(1, options.height - 1);
    const double bg[3] = {0.975 - 0.11 * g, 0.975 - 0.10 * g, 0.98 - 0.09 * g};
    for (int x = 0; x < options.width; ++x) {
      double acc[4] = {0, 0, 0, 0};
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const std::uint8_t* p = &buffer[(static_cast<size_t>(y * ss + sy) * W + (x * ss + sx)) * 4];
          for (int k = 0; k < 4; ++k) acc[k] += p[k];
        }
      const double a = acc[3] * inv;
      std::uint8_t* o = out.pixel(x, y);
      for (int k = 0; k < 3; ++k) o[k] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(acc[k] * inv + bg[k] * (1.0 - a), 0.0, 1.0)));
      o[3] = 255;
    }
  }
  return out;
}

}  // namespace rgnf
