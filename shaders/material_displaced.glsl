// Program: the material preview with true displacement (material.displacement, contract
// "Displacement"): a mesh point p with unit normal nu is drawn at p + A (n(p) - midlevel) nu,
// n the noise in the material's mapping (material_mapping.glsl), A = u_amplitude.
//
// Always compiled with GN_GRADIENT (the library sums vec4 (n, dn/dd), lib/kernel.glsl): the
// shading normal comes from the analytic gradient, no finite differences. Two methods (one
// define each, designer.material.preview):
//
// DISPLACE_TESSELLATED (stages VERTEX, TESS_CONTROL, TESS_EVALUATION, FRAGMENT; the mesh's
//   triangles are the patches). The control stage sets each edge's level from its
//   screen-space length, u_pixels_per_edge pixels per segment, clamped to [1,
//   gl_MaxTessGenLevel]: a function of the edge's two end points only (symmetric in them),
//   so the two triangles that share an edge give it the same level (no cracks). The
//   evaluation stage interpolates p, nu (renormalised), uv and the tangents, evaluates n and
//   moves the vertex to p + A (n - midlevel) nu. With DEBUG_VERTICES it also appends a record
//   (p, n; nu; p'; uv) per evaluated vertex to a storage buffer (the tests' readback).
//
// DISPLACE_PER_PIXEL (stages VERTEX, FRAGMENT): relief mapping on the undivided mesh. The
//   vertex stage draws a shell, the mesh pushed along its normals to the highest height
//   u_height_high = A * (+-GN_RELIEF_SIGMAS) - A midlevel; each fragment follows its view ray
//   down through the layer [u_height_low, u_height_high] (a linear search of
//   u_relief_steps steps, 2.5 times more at grazing incidence, then u_relief_refine steps of
//   regula falsi) until it is below the height
//   field A (n - midlevel), with n clamped to +-GN_RELIEF_SIGMAS. Heights are measured from a
//   local model of the base surface: the sphere (or plane) through the fragment's base
//   point p0 with normal nu0 whose curvature kappa is the mesh's normal curvature along the
//   ray's tangential direction t, kappa = t^T S t with S the vertex shape tensors
//   interpolated (designer.material.relief.vertex_shape_tensors): for a point x, d = x - p0,
//   m = kappa d + nu0,
//       height(x) = (kappa |d|^2 + 2 <d, nu0>) / (1 + |m|),  foot normal m / |m|,
//   exact for a sphere of radius 1 / kappa (kappa < 0: concave) and the plane (kappa = 0).
//   A ray that leaves the shell again without a hit is discarded, so the silhouette moves.
//   Back faces (the ray leaving the surface) of curved parts are discarded; those of flat
//   parts (S = 0: the plane seen from behind) show the un-displaced base plane, shaded
//   with the displacement's bumps. The depth written is the hit's.
//
// Both shade each pixel alike (material_shading.glsl): n and its gradient are evaluated at
// the pixel's base point (the tessellation's interpolated p, or the relief's foot point),
// t = unit_of(n), and the shading normal is normalize(nu - grad_s H), H = A (n - midlevel) +
// height * t (the displacement plus the material's bump), grad_s the gradient along the
// tangent plane (for the uv mapping carried through the uv tangent frame dP/du, dP/dv). The
// change of nu along the surface (curvature) is left out of the normal: exact on the plane,
// a relative error of about |H| kappa on curved meshes.
//
// Vertex attributes: in_position, in_normal, in_uv, in_dpdu, in_dpdv (Mesh.interleaved) and,
// per pixel, in_shape_diagonal (S_xx, S_yy, S_zz) and in_shape_off_diagonal (S_xy, S_xz,
// S_yz) of the shape tensor (object units^-1).

#if !defined GN_GRADIENT
#error "material_displaced.glsl needs GN_GRADIENT"
#endif

uniform mat4 u_view_projection;
uniform float u_amplitude;       // A, object units per unit of n
uniform float u_midlevel;        // the n that stays in place

#if defined VERTEX_SHADER

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec3 in_dpdu;
layout(location = 4) in vec3 in_dpdv;

#if defined DISPLACE_TESSELLATED
out vec3 c_position;
out vec3 c_normal;
out vec2 c_uv;
out vec3 c_dpdu;
out vec3 c_dpdv;

void main() {
    c_position = in_position;
    c_normal = in_normal;
    c_uv = in_uv;
    c_dpdu = in_dpdu;
    c_dpdv = in_dpdv;
    gl_Position = u_view_projection * vec4(in_position, 1.0);
}
#else
layout(location = 5) in vec3 in_shape_diagonal;
layout(location = 6) in vec3 in_shape_off_diagonal;
uniform float u_height_high;     // the shell's height above the mesh, object units

// centroid: a pixel the shell only partly covers is evaluated inside the shell, not at an
// extrapolated point beyond its rim (4x MSAA)
centroid out vec3 v_position;
centroid out vec3 v_normal;
centroid out vec2 v_uv;
centroid out vec3 v_dpdu;
centroid out vec3 v_dpdv;
centroid out vec3 v_shell;
centroid out vec3 v_shape_diagonal;
centroid out vec3 v_shape_off_diagonal;

void main() {
    v_position = in_position;
    v_normal = in_normal;
    v_uv = in_uv;
    v_dpdu = in_dpdu;
    v_dpdv = in_dpdv;
    v_shape_diagonal = in_shape_diagonal;
    v_shape_off_diagonal = in_shape_off_diagonal;
    v_shell = in_position + u_height_high * in_normal;
    gl_Position = u_view_projection * vec4(v_shell, 1.0);
}
#endif

#elif defined TESS_CONTROL_SHADER

layout(vertices = 3) out;

in vec3 c_position[];
in vec3 c_normal[];
in vec2 c_uv[];
in vec3 c_dpdu[];
in vec3 c_dpdv[];
out vec3 e_position[];
out vec3 e_normal[];
out vec2 e_uv[];
out vec3 e_dpdu[];
out vec3 e_dpdv[];

uniform vec2 u_viewport;         // target size, pixels
uniform float u_pixels_per_edge; // wanted screen length of one tessellated segment, pixels

// Level of the edge a-b: its projected length over u_pixels_per_edge; the finest level when
// an end is at or behind the eye. Symmetric in a and b.
float edge_level(vec3 a, vec3 b) {
    float finest = float(gl_MaxTessGenLevel);
    vec4 clip_a = u_view_projection * vec4(a, 1.0);
    vec4 clip_b = u_view_projection * vec4(b, 1.0);
    if (clip_a.w <= 1.0e-3 || clip_b.w <= 1.0e-3) {
        return finest;
    }
    vec2 screen_a = 0.5 * u_viewport * clip_a.xy / clip_a.w;
    vec2 screen_b = 0.5 * u_viewport * clip_b.xy / clip_b.w;
    return clamp(length(screen_a - screen_b) / u_pixels_per_edge, 1.0, finest);
}

void main() {
    e_position[gl_InvocationID] = c_position[gl_InvocationID];
    e_normal[gl_InvocationID] = c_normal[gl_InvocationID];
    e_uv[gl_InvocationID] = c_uv[gl_InvocationID];
    e_dpdu[gl_InvocationID] = c_dpdu[gl_InvocationID];
    e_dpdv[gl_InvocationID] = c_dpdv[gl_InvocationID];
    if (gl_InvocationID == 0) {
        // outer level k belongs to the edge opposite corner k
        float l0 = edge_level(c_position[1], c_position[2]);
        float l1 = edge_level(c_position[2], c_position[0]);
        float l2 = edge_level(c_position[0], c_position[1]);
        gl_TessLevelOuter[0] = l0;
        gl_TessLevelOuter[1] = l1;
        gl_TessLevelOuter[2] = l2;
        gl_TessLevelInner[0] = max(max(l0, l1), l2);
    }
}

#elif defined TESS_EVALUATION_SHADER

layout(triangles, fractional_odd_spacing, ccw) in;

#include "material_mapping.glsl"

in vec3 e_position[];
in vec3 e_normal[];
in vec2 e_uv[];
in vec3 e_dpdu[];
in vec3 e_dpdv[];
out vec3 f_base;                 // undisplaced point p
out vec3 f_normal;               // nu
out vec2 f_uv;
out vec3 f_dpdu;
out vec3 f_dpdv;
out vec3 f_point;                // displaced point p'

#if defined DEBUG_VERTICES
// One record of 4 vec4 per evaluated vertex: (p, n), (nu, 0), (p', 0), (uv, 0, 0).
layout(std430, binding = 4) buffer GnDisplacedCount { uint record_count; };
layout(std430, binding = 5) writeonly buffer GnDisplacedRecords { vec4 records[]; };
uniform uint u_record_capacity;  // records the buffer holds
#endif

void main() {
    vec3 b = gl_TessCoord;
    vec3 p = b.x * e_position[0] + b.y * e_position[1] + b.z * e_position[2];
    vec3 nu = normalize(b.x * e_normal[0] + b.y * e_normal[1] + b.z * e_normal[2]);
    vec2 uv = b.x * e_uv[0] + b.y * e_uv[1] + b.z * e_uv[2];
#if defined MAPPING_UV
    ivec2 cell;
    vec2 frac;
    mapped_cell(p, uv, cell, frac);
    float n = _gn_gabor2d_cell(cell, frac).x;
#else
    ivec3 cell;
    vec3 frac;
    mapped_cell(p, uv, cell, frac);
#if defined MAPPING_SURFACE
    float n = _gn_surface3d_cell(cell, frac, nu).x;
#else
    float n = _gn_gabor3d_cell(cell, frac).x;
#endif
#endif
    vec3 moved = p + (u_amplitude * (n - u_midlevel)) * nu;
    f_base = p;
    f_normal = nu;
    f_uv = uv;
    f_dpdu = b.x * e_dpdu[0] + b.y * e_dpdu[1] + b.z * e_dpdu[2];
    f_dpdv = b.x * e_dpdv[0] + b.y * e_dpdv[1] + b.z * e_dpdv[2];
    f_point = moved;
#if defined DEBUG_VERTICES
    uint index = atomicAdd(record_count, 1u);
    if (index < u_record_capacity) {
        records[4u * index] = vec4(p, n);
        records[4u * index + 1u] = vec4(nu, 0.0);
        records[4u * index + 2u] = vec4(moved, 0.0);
        records[4u * index + 3u] = vec4(uv, 0.0, 0.0);
    }
#endif
    gl_Position = u_view_projection * vec4(moved, 1.0);
}

#elif defined FRAGMENT_SHADER

#include "material_mapping.glsl"
#include "material_shading.glsl"

uniform float u_height;          // the material's bump height at t = 1, object units
uniform vec3 u_eye;              // camera position, object units
layout(location = 0) out vec4 f_colour;  // sRGB colour, alpha 1 (coverage after resolve)

// n and its gradient along the tangent plane of `normal` (object space), at the base point
// `point` (uv: at `uv`, through the tangent frame dpdu, dpdv; zero where it is degenerate).
vec4 surface_noise(vec3 point, vec3 normal, vec2 uv, vec3 dpdu, vec3 dpdv) {
#if defined MAPPING_UV
    ivec2 cell;
    vec2 frac;
    mapped_cell(point, uv, cell, frac);
    vec4 sum = _gn_gabor2d_cell(cell, frac);  // (n, dn/dd): nominal cells
    vec2 per_uv = sum.yz * u_uv_to_cells;
#if defined GN_PERIODIC
    per_uv = per_uv * u_cell_scale;  // periodic cells -> nominal cells
#endif
    float a = dot(dpdu, dpdu);
    float b = dot(dpdu, dpdv);
    float c = dot(dpdv, dpdv);
    float det = a * c - b * b;
    vec3 gradient = vec3(0.0);
    if (det > 1.0e-6 * a * c && det > 0.0) {  // grad_s = [dP/du dP/dv] G^-1 (n_u, n_v)
        vec2 w = vec2(c * per_uv.x - b * per_uv.y, a * per_uv.y - b * per_uv.x) / det;
        gradient = w.x * dpdu + w.y * dpdv;
    }
#else
    ivec3 cell;
    vec3 frac;
    mapped_cell(point, uv, cell, frac);
#if defined MAPPING_SURFACE
    vec4 sum = _gn_surface3d_cell(cell, frac, normal);
#else
    vec4 sum = _gn_gabor3d_cell(cell, frac);
#endif
    vec3 gradient = sum.yzw * u_object_to_cells;
#endif
    return vec4(sum.x, gradient - dot(gradient, normal) * normal);
}

// sRGB colour of a base point (normal `normal`, value and tangential gradient `noise`) drawn
// at `shown` (its displaced position).
vec4 shade(vec3 normal, vec4 noise, vec3 shown) {
    float t = unit_of(noise.x);
    float bump = (t > 0.0 && t < 1.0) ? u_height / 6.0 : 0.0;  // d(height t)/dn
    vec3 shading_normal = normalize(normal - (u_amplitude + bump) * noise.yzw);
    vec3 view = normalize(u_eye - shown);
    if (dot(shading_normal, view) < 0.0 && dot(normal, view) < 0.0) {
        shading_normal = -shading_normal;  // back faces (the plane seen from behind)
    }
    return vec4(linear_to_srgb(shaded_colour(shading_normal, view, t)), 1.0);
}

#if defined DISPLACE_TESSELLATED

in vec3 f_base;
in vec3 f_normal;
in vec2 f_uv;
in vec3 f_dpdu;
in vec3 f_dpdv;
in vec3 f_point;

void main() {
    vec3 normal = normalize(f_normal);
    f_colour = shade(normal, surface_noise(f_base, normal, f_uv, f_dpdu, f_dpdv), f_point);
}

#else

centroid in vec3 v_position;
centroid in vec3 v_normal;
centroid in vec2 v_uv;
centroid in vec3 v_dpdu;
centroid in vec3 v_dpdv;
centroid in vec3 v_shell;
centroid in vec3 v_shape_diagonal;
centroid in vec3 v_shape_off_diagonal;

uniform float u_height_low;      // the layer's lowest height, object units
uniform float u_height_high;     // its highest (the shell)
uniform int u_relief_steps;      // linear-search steps at normal incidence (x2.5 at grazing)
uniform int u_relief_refine;     // regula falsi steps after the linear search

// The local base surface of this fragment (see the header).
vec3 g_p0;
vec3 g_nu0;
float g_kappa;

// Height of x above the base surface; its foot point and the normal there.
float height_of(vec3 x, out vec3 foot, out vec3 foot_normal) {
    vec3 d = x - g_p0;
    vec3 m = g_kappa * d + g_nu0;
    float length_m = max(length(m), 1.0e-6);
    float height = (g_kappa * dot(d, d) + 2.0 * dot(d, g_nu0)) / (1.0 + length_m);
    foot_normal = m / length_m;
    foot = x - height * foot_normal;
    return height;
}

// uv of a foot point (first order through the tangent frame at the fragment).
vec2 foot_uv(vec3 foot) {
    float a = dot(v_dpdu, v_dpdu);
    float b = dot(v_dpdu, v_dpdv);
    float c = dot(v_dpdv, v_dpdv);
    float det = a * c - b * b;
    vec3 delta = foot - g_p0;
    vec2 r = vec2(dot(v_dpdu, delta), dot(v_dpdv, delta));
    bool ok = det > 1.0e-6 * a * c && det > 0.0;
    return v_uv + (ok ? vec2(c * r.x - b * r.y, a * r.y - b * r.x) / det : vec2(0.0));
}

// Height of x above the height field A (n - midlevel) (n clamped), with the foot's noise.
float clearance(vec3 x, out vec3 foot, out vec3 foot_normal, out vec4 noise) {
    float height = height_of(x, foot, foot_normal);
    noise = surface_noise(foot, foot_normal, foot_uv(foot), v_dpdu, v_dpdv);
    float n = clamp(noise.x, -GN_RELIEF_SIGMAS, GN_RELIEF_SIGMAS);
    return height - u_amplitude * (n - u_midlevel);
}

void main() {
    g_p0 = v_position;
    g_nu0 = normalize(v_normal);
    vec3 entry = v_shell;
    vec3 direction = normalize(entry - u_eye);
    float cosine = -dot(direction, g_nu0);
    vec3 diagonal = v_shape_diagonal;
    vec3 off = v_shape_off_diagonal;
    mat3 shape = mat3(diagonal.x, off.x, off.y, off.x, diagonal.y, off.z, off.y, off.z,
                      diagonal.z);
    vec3 tangential = direction + cosine * g_nu0;
    float tangential_length = length(tangential);
    if (tangential_length > 1.0e-4) {
        vec3 t = tangential / tangential_length;
        g_kappa = dot(t, shape * t);  // normal curvature along the ray's direction
    } else {
        g_kappa = 0.5 * (diagonal.x + diagonal.y + diagonal.z);  // head-on: the mean
    }
    // Length of the ray inside the layer: down to the lowest height (plane; an upper bound
    // when concave), or, convex, to the inner sphere of radius R + h_low about the model's
    // centre (R = 1 / kappa), or across the shell's sphere and out when it passes beside it.
    float thickness = u_height_high - u_height_low;
    float travel = thickness / max(cosine, 0.02);
    if (g_kappa > 1.0e-3) {
        float radius = 1.0 / g_kappa;
        vec3 e = entry - (g_p0 - radius * g_nu0);
        float b = dot(e, direction);
        float inner = max(radius + u_height_low, 0.0);
        float disc = b * b - (dot(e, e) - inner * inner);
        travel = disc > 0.0 ? -b - sqrt(disc) : -2.0 * b;
        travel = max(travel, 0.0) * 1.001 + 1.0e-4;
    }
    // no steps on a back face (cosine <= 0: the ray leaves the surface there). Few steps:
    // llvmpipe ends every loop of a fragment after 65535 iterations in all (its loop
    // limiter), and each noise evaluation runs a few hundred of them.
    int steps = cosine > 0.0 ? int(float(u_relief_steps) * mix(2.5, 1.0, cosine)) : 0;
    float step_length = travel / float(max(steps, 1));
    vec3 foot;
    vec3 foot_normal;
    vec4 noise;
    float above = 0.0;  // the last distance above the height field, and its clearance
    float clear_above = u_height_high;
    float below = -1.0;  // the first below it
    float clear_below = 0.0;
    for (int i = 1; i <= steps; ++i) {
        float s = step_length * float(i);
        float clear = clearance(entry + s * direction, foot, foot_normal, noise);
        if (clear <= 0.0) {
            below = s;
            clear_below = clear;
            break;
        }
        above = s;
        clear_above = clear;
    }
    // A miss (a back face, or the ray left the layer: beyond the displaced silhouette) gets
    // the far depth, which fails the depth test, besides the discard.
    bool found = below >= 0.0;
    gl_FragDepth = 1.0;
    f_colour = vec4(0.0);
    if (found) {
        for (int i = 0; i < u_relief_refine; ++i) {  // regula falsi between above and below
            float w = clear_above / max(clear_above - clear_below, 1.0e-9);
            float middle = mix(above, below, clamp(w, 0.1, 0.9));
            vec3 f;
            vec3 fn;
            vec4 nz;
            float clear = clearance(entry + middle * direction, f, fn, nz);
            if (clear <= 0.0) {
                below = middle;
                clear_below = clear;
                foot = f;
                foot_normal = fn;
                noise = nz;
            } else {
                above = middle;
                clear_above = clear;
            }
        }
        vec3 hit = entry + below * direction;
        vec4 clip = u_view_projection * vec4(hit, 1.0);
        gl_FragDepth = clamp(0.5 + 0.5 * clip.z / clip.w, 0.0, 1.0);
        f_colour = shade(foot_normal, noise, hit);
    }
    // A back face of a flat part (the plane seen from behind, S = 0): no relief (the
    // height field is seen from below), the un-displaced base plane instead, where the ray
    // crosses it, shaded with the displacement's bumps. Curved back faces (closed meshes)
    // stay discarded: they are hidden, and at a moved silhouette they must not show.
    float facing = dot(direction, g_nu0);
    // (flat: every entry of the shape tensor ~0, not only the curvature along this ray, so
    // a torus's back, flat along one direction, stays discarded)
    vec3 flatness = max(abs(diagonal), abs(off));
    bool flat_part = max(flatness.x, max(flatness.y, flatness.z)) < 1.0e-3;
    if (!found && cosine <= 0.0 && flat_part && facing > 1.0e-4) {
        vec3 base = entry + (dot(g_p0 - entry, g_nu0) / facing) * direction;
        noise = surface_noise(base, g_nu0, foot_uv(base), v_dpdu, v_dpdv);
        vec4 clip = u_view_projection * vec4(base, 1.0);
        gl_FragDepth = clamp(0.5 + 0.5 * clip.z / clip.w, 0.0, 1.0);
        // seen from the -nu side: the front's shading normal negated (normal -nu, gradient
        // negated), so no bumped normal turns towards the light that the back faces away from
        f_colour = shade(-g_nu0, vec4(noise.x, -noise.yzw), base);
        found = true;
    }
    if (!found) {
        discard;
    }
}

#endif  // DISPLACE_TESSELLATED

#endif
