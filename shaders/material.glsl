// Program: Gabor noise on a mesh, shaded as a physically based material (material preview).
//
// One of three mappings (compile-time define), at each fragment:
//   MAPPING_UV       2D noise at c_xy + (uv - 0.5) * uv_scale * k * e  (lib/gabor.glsl, 2D);
//                    with GN_PERIODIC (a periodic design) the baked texture set's mapping
//                    (x0, y0) + uv * uv_scale * P of the exact periodic noise: the cells are
//                    the periodic ones (side P / k), u_center_* the split of (x0, y0),
//                    u_uv_to_cells = uv_scale * k, and the cells are wrapped for the hash
//                    (_gn_periodic_cells), so u and u + 1 give the same noise
//   MAPPING_SURFACE  setup-free surface noise at c + k x with the interpolated normal
//                    (lib/surface.glsl)
//   MAPPING_SOLID    solid noise at c + k x (lib/gabor.glsl, 3D)
// where x is the object-space point, c the centre of the spec's view window at z = view.z and
// k the noise units per object unit (designer.material.preview, designer.spec.Material). The
// centre is passed split into (cell, frac) and the object offset is added in cell units, so
// only the small offset k x / s is float32.
//
// Output (default): RGBA8, sRGB-encoded colour of a GGX (Trowbridge-Reitz) + Smith
// height-correlated + Schlick Fresnel BRDF with a Lambert diffuse term, two directional lights
// and a hemisphere ambient. The noise drives, through t = clamp(0.5 + n / 6, 0, 1): albedo
// (the colormap LUT at t, or a constant), roughness mix(r_min, r_max, t), metalness
// mix(m_min, m_max, t) and a bump height `height * t` (object units) whose gradient along the
// tangent plane (forward differences of step u_fd_step, lib/noise_fd.glsl) tilts the normal.
//
// GN_FOOTPRINT: anti-aliased: every kernel is filtered with the shaded point's screen-space
// footprint (lib/footprint.glsl): a Gaussian of a quarter of J J^T, J the derivatives of the
// noise point per pixel (dFdx, dFdy; half a pixel's standard deviation, as the renders'
// filter), so a far or grazing view of fine noise fades to its mean instead of aliasing.
// Footprints under 0.1 % of a cell's envelope use the unfiltered functions. Tests can fix
// the covariance (u_footprint_fixed).
//
// OUTPUT_VALUES: four float targets instead: location 0 R32F the noise n, location 1 RGBA32F
// the object-space point (w = 1 on the mesh), location 2 RGBA32F the unit normal used,
// location 3 RG32F the interpolated texture coordinate.
//
// Vertex attributes: in_position (object units), in_normal, in_uv, in_dpdu, in_dpdv
// (designer.material.meshes.Mesh.interleaved).

#if defined VERTEX_SHADER

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec3 in_dpdu;
layout(location = 4) in vec3 in_dpdv;

uniform mat4 u_view_projection;

out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_dpdu;
out vec3 v_dpdv;

void main() {
    v_position = in_position;
    v_normal = in_normal;
    v_uv = in_uv;
    v_dpdu = in_dpdu;
    v_dpdv = in_dpdv;
    gl_Position = u_view_projection * vec4(in_position, 1.0);
}

#elif defined FRAGMENT_SHADER

#include "lib/noise_fd.glsl"
#include "material_mapping.glsl"
#if defined GN_FOOTPRINT
#include "lib/footprint.glsl"
uniform int u_footprint_fixed;        // 1: u_footprint_covariance at every point (tests)
uniform mat3 u_footprint_covariance;  // nominal cell units^2
uniform int u_footprint_max_reach;    // cells per axis at most (lib/footprint.glsl)
#endif

in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_dpdu;
in vec3 v_dpdv;

uniform float u_fd_step;         // finite-difference step, object units

#if !defined OUTPUT_VALUES
uniform float u_height;          // bump height at t = 1, object units
uniform vec3 u_eye;              // camera position, object units
layout(location = 0) out vec4 f_colour;
#else
layout(location = 0) out float f_noise;
layout(location = 1) out vec4 f_position;
layout(location = 2) out vec4 f_normal;
layout(location = 3) out vec2 f_uv;
#endif

// ---- noise through the mapping -------------------------------------------------------------

vec3 mapped_noise_fd(vec3 point, vec3 normal, vec2 uv, vec3 o1, vec3 o2);

#if defined GN_FOOTPRINT
// The footprint covariance (nominal cell units^2) of this fragment's noise point. Called at
// the top of main (uniform control flow, where derivatives are defined).
mat3 footprint_covariance(vec3 point, vec2 uv) {
    if (u_footprint_fixed != 0) {
        return u_footprint_covariance;
    }
#if defined MAPPING_UV
    vec2 jx = dFdx(uv) * u_uv_to_cells;
    vec2 jy = dFdy(uv) * u_uv_to_cells;
#if defined GN_PERIODIC
    jx = jx * u_cell_scale;  // periodic cells -> nominal cells, as the kernel offsets
    jy = jy * u_cell_scale;
#endif
    vec3 ax = vec3(jx, 0.0);
    vec3 ay = vec3(jy, 0.0);
#else
    vec3 ax = dFdx(point) * u_object_to_cells;
    vec3 ay = dFdy(point) * u_object_to_cells;
#endif
    return 0.25 * (outerProduct(ax, ax) + outerProduct(ay, ay));
}

mat3 g_covariance;  // set by main before any noise is evaluated

bool footprint_matters() {
    float largest = max(max(g_covariance[0][0], g_covariance[1][1]), g_covariance[2][2]);
    return 2.0 * u_envelope_rate * largest > 1.0e-3;
}
#endif

float mapped_noise(vec3 point, vec3 normal, vec2 uv) {
#if defined GN_FOOTPRINT
    if (footprint_matters()) {
        return mapped_noise_fd(point, normal, uv, vec3(0.0), vec3(0.0)).x;
    }
#endif
#if defined MAPPING_UV
    ivec2 cell;
    vec2 frac;
    mapped_cell(point, uv, cell, frac);
    return _gn_gabor2d_cell(cell, frac);
#else
    ivec3 cell;
    vec3 frac;
    mapped_cell(point, uv, cell, frac);
#if defined MAPPING_SURFACE
    return _gn_surface3d_cell(cell, frac, normal);
#else
    return _gn_gabor3d_cell(cell, frac);
#endif
#endif
}

// (n(p), n(p + o1), n(p + o2)) in one pass (lib/noise_fd.glsl); o1, o2 are object-space
// offsets, or UV offsets (in .xy) for the uv mapping.
vec3 mapped_noise_fd(vec3 point, vec3 normal, vec2 uv, vec3 o1, vec3 o2) {
#if defined MAPPING_UV
    ivec2 cell;
    vec2 frac;
    mapped_cell(point, uv, cell, frac);
    vec2 e1 = o1.xy * u_uv_to_cells;
    vec2 e2 = o2.xy * u_uv_to_cells;
#if defined GN_FOOTPRINT
    if (footprint_matters()) {
        GnFootprint fp = _gn_footprint(g_covariance, 2, u_footprint_max_reach);
#if defined GN_PERIODIC
        e1 = e1 * u_cell_scale;  // as _gn_gabor2d_fd does
        e2 = e2 * u_cell_scale;
#endif
        return _gn_gabor2d_fd_filtered(cell, frac, e1, e2, fp);
    }
#endif
    return _gn_gabor2d_fd(cell, frac, e1, e2);
#else
    ivec3 cell;
    vec3 frac;
    mapped_cell(point, uv, cell, frac);
#if defined MAPPING_SURFACE
    bool surface = true;
#else
    bool surface = false;
#endif
    vec3 e1 = o1 * u_object_to_cells;
    vec3 e2 = o2 * u_object_to_cells;
#if defined GN_FOOTPRINT
    if (footprint_matters()) {
        GnFootprint fp = _gn_footprint(g_covariance, 3, u_footprint_max_reach);
        return _gn_gabor3d_fd_filtered(cell, frac, normal, e1, e2, surface, fp);
    }
#endif
    return _gn_gabor3d_fd(cell, frac, normal, e1, e2, surface);
#endif
}

#if defined OUTPUT_VALUES

void main() {
    vec3 normal = normalize(v_normal);
#if defined GN_FOOTPRINT
    g_covariance = footprint_covariance(v_position, v_uv);
#endif
    f_noise = mapped_noise(v_position, normal, v_uv);
    f_position = vec4(v_position, 1.0);
    f_normal = vec4(normal, 1.0);
    f_uv = v_uv;
}

#else

#include "material_shading.glsl"

// Offset in UV of an object-space offset `delta` in the tangent plane (least squares through
// the Jacobian [dP/du dP/dv]); ok = false where the parametrisation is degenerate.
vec2 uv_offset(vec3 delta, out bool ok) {
    float a = dot(v_dpdu, v_dpdu);
    float b = dot(v_dpdu, v_dpdv);
    float c = dot(v_dpdv, v_dpdv);
    float det = a * c - b * b;
    ok = det > 1.0e-6 * a * c && det > 0.0;
    vec2 r = vec2(dot(v_dpdu, delta), dot(v_dpdv, delta));
    return ok ? vec2(c * r.x - b * r.y, a * r.y - b * r.x) / det : vec2(0.0);
}

void main() {
    vec3 normal = normalize(v_normal);
#if defined GN_FOOTPRINT
    g_covariance = footprint_covariance(v_position, v_uv);
#endif
    vec3 view = normalize(u_eye - v_position);
    float t;
    vec3 shading_normal = normal;
    if (u_height > 0.0) {
        // Bump: forward differences of the height field height * t along an orthonormal
        // tangent basis (t1, t2) of the interpolated normal; n' = normalize(n - grad h).
        vec3 helper = abs(normal.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
        vec3 t1 = normalize(cross(helper, normal));
        vec3 t2 = cross(normal, t1);
        float h = u_fd_step;
        bool ok = true;
#if defined MAPPING_UV
        bool ok1;
        bool ok2;
        vec3 o1 = vec3(uv_offset(h * t1, ok1), 0.0);
        vec3 o2 = vec3(uv_offset(h * t2, ok2), 0.0);
        ok = ok1 && ok2;
#else
        vec3 o1 = h * t1;
        vec3 o2 = h * t2;
#endif
        vec3 values = mapped_noise_fd(v_position, normal, v_uv, o1, o2);
        t = unit_of(values.x);
        if (ok) {
            float t_1 = unit_of(values.y);
            float t_2 = unit_of(values.z);
            vec3 gradient = u_height * ((t_1 - t) * t1 + (t_2 - t) * t2) / h;
            shading_normal = normalize(normal - gradient);
        }
    } else {
        t = unit_of(mapped_noise(v_position, normal, v_uv));
    }
    if (dot(shading_normal, view) < 0.0 && dot(normal, view) < 0.0) {
        shading_normal = -shading_normal;  // back faces (the plane seen from behind)
    }

    vec3 colour = shaded_colour(shading_normal, view, t);
    f_colour = vec4(linear_to_srgb(colour), 1.0);
}

#endif  // OUTPUT_VALUES

#endif
