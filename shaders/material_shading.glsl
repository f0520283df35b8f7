// The material preview's shading (shared by material.glsl and material_displaced.glsl): a GGX
// (Trowbridge-Reitz) + Smith height-correlated + Schlick Fresnel BRDF with a Lambert diffuse
// term, two directional lights and a hemisphere ambient, in linear RGB. The noise's unit t
// drives albedo (the colormap LUT at t, or a constant), roughness mix(r_min, r_max, t) and
// metalness mix(m_min, m_max, t). Fragment stage only.

layout(binding = 2) uniform sampler2D u_colormap;  // 256 x 1, sRGB-encoded colormap of t
uniform int u_use_colormap;
uniform vec3 u_albedo;           // linear RGB, when u_use_colormap == 0
uniform vec2 u_roughness;        // (r_min, r_max)
uniform vec2 u_metalness;        // (m_min, m_max)
uniform vec3 u_light_direction[2];  // towards each light, unit
uniform vec3 u_light_color[2];      // radiance-scaled colour (linear)
uniform vec3 u_sky;              // hemisphere ambient, upper
uniform vec3 u_ground;           // hemisphere ambient, lower

// --------------------------------------------------------------------------------

const float PI = 3.141592653589793;

vec3 srgb_to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

vec3 linear_to_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// GGX / Trowbridge-Reitz normal distribution, alpha = roughness^2.
float ndf_ggx(float n_dot_h, float alpha) {
    float a2 = alpha * alpha;
    float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

// Smith height-correlated visibility V = G / (4 n.l n.v) (Heitz 2014).
float visibility_smith(float n_dot_v, float n_dot_l, float alpha) {
    float a2 = alpha * alpha;
    float gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    float gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    return 0.5 / max(gv + gl, 1.0e-7);
}

vec3 fresnel_schlick(vec3 f0, float cosine) {
    return f0 + (1.0 - f0) * pow(1.0 - clamp(cosine, 0.0, 1.0), 5.0);
}

vec3 direct_light(vec3 n, vec3 v, vec3 l, vec3 base, float roughness, float metalness) {
    float n_dot_l = dot(n, l);
    if (n_dot_l <= 0.0) {
        return vec3(0.0);
    }
    float alpha = max(roughness * roughness, 2.0e-3);
    vec3 h = normalize(v + l);
    float n_dot_v = max(dot(n, v), 1.0e-4);
    float n_dot_h = max(dot(n, h), 0.0);
    vec3 f0 = mix(vec3(0.04), base, metalness);
    vec3 fresnel = fresnel_schlick(f0, dot(v, h));
    vec3 specular = ndf_ggx(n_dot_h, alpha) * visibility_smith(n_dot_v, n_dot_l, alpha) * fresnel;
    vec3 diffuse = (1.0 - fresnel) * (1.0 - metalness) * base / PI;
    return (diffuse + specular) * n_dot_l;
}

vec3 ambient_light(vec3 n, vec3 v, vec3 base, float roughness, float metalness) {
    vec3 f0 = mix(vec3(0.04), base, metalness);
    vec3 irradiance = mix(u_ground, u_sky, 0.5 + 0.5 * n.y);
    vec3 r = reflect(-v, n);
    vec3 reflected = mix(u_ground, u_sky, smoothstep(-0.3, 0.3, r.y));
    vec3 fresnel = fresnel_schlick(f0, max(dot(n, v), 0.0)) * (1.0 - 0.6 * roughness);
    vec3 glossy = mix(reflected, irradiance, roughness);
    return (1.0 - fresnel) * (1.0 - metalness) * base * irradiance + fresnel * glossy;
}

// Linear RGB leaving a point of unit t with shading normal n towards the unit view vector.
vec3 shaded_colour(vec3 n, vec3 view, float t) {
    vec3 base = u_use_colormap != 0
        ? srgb_to_linear(texture(u_colormap, vec2((t * 255.0 + 0.5) / 256.0, 0.5)).rgb)
        : u_albedo;
    float roughness = clamp(mix(u_roughness.x, u_roughness.y, t), 0.0, 1.0);
    float metalness = clamp(mix(u_metalness.x, u_metalness.y, t), 0.0, 1.0);

    vec3 colour = ambient_light(n, view, base, roughness, metalness);
    for (int i = 0; i < 2; ++i) {
        colour += u_light_color[i]
            * direct_light(n, view, u_light_direction[i], base, roughness, metalness);
    }
    return colour;
}
