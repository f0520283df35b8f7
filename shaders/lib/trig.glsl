// Cosine and sine of angles given in turns (cycles), by polynomial: cheaper than the built-in
// cos/sin on llvmpipe (which reduce the argument modulo pi/2 in several steps) and accurate
// to 2e-7 absolute, far below what the noise needs (only the truncation test is bit-exact).
//
// Interface (library-internal: _gn_*; an exported shader's API is gn_*):
//   float _gn_cos_cycles(float t)    cos(2 pi t)
//   float _gn_sin_cycles(float t)    sin(2 pi t)
//   vec2  _gn_cis_cycles(float t)    (cos(2 pi t), sin(2 pi t)) = exp(i 2 pi t)

// ---- Private from here: _gn_* are the library's internals, not an exported shader's API

// cos(2 pi t) = sin(2 pi s) with s = 1/4 - |t - round(t)| in [-1/4, 1/4]: an odd minimax
// polynomial of degree 9 in s (max error 2e-7 in float32).
float _gn_cos_cycles(float t) {
    float s = 0.25 - abs(t - floor(t + 0.5));
    float s2 = s * s;
    float p = 39.536808013916016;
    p = p * s2 - 76.54979705810547;
    p = p * s2 + 81.60100555419922;
    p = p * s2 - 41.34165573120117;
    p = p * s2 + 6.283185005187988;
    return p * s;
}

float _gn_sin_cycles(float t) {
    return _gn_cos_cycles(t - 0.25);
}

vec2 _gn_cis_cycles(float t) {
    return vec2(_gn_cos_cycles(t), _gn_sin_cycles(t));
}
