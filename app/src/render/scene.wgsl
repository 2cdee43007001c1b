// Lit, coloured instanced meshes: the 3D scene of a game (see render/mod.rs). One directional
// light (the window's daylight) with a shadow map ((2r+1)² PCF taps, r = light_dir.w, at full
// quality; one tap at fast, lit per vertex), a sky/ground ambient term, and a
// Blinn–Phong highlight whose sharpness and strength follow each item's roughness.

struct Camera {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: the direction the light travels (world); w: the shadow filter's radius r, texels.
    light_dir: vec4<f32>,
    // World → the shadow map's clip space.
    light_view_proj: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var shadow_map: texture_depth_2d;
@group(1) @binding(1) var shadow_sampler: sampler_comparison;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct InstanceIn {
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) n0: vec4<f32>,
    @location(7) n1: vec4<f32>,
    @location(8) n2: vec4<f32>,
    @location(9) colour: vec4<f32>,
    // x: roughness (0–1).
    @location(10) material: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) world: vec3<f32>,
    @location(3) material: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn, i: InstanceIn) -> VsOut {
    let model = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let normal_matrix = mat3x3<f32>(i.n0.xyz, i.n1.xyz, i.n2.xyz);
    let world = model * vec4<f32>(v.position, 1.0);
    var out: VsOut;
    out.clip = camera.view_proj * world;
    out.normal = normalize(normal_matrix * v.normal);
    out.colour = i.colour;
    out.world = world.xyz;
    out.material = i.material;
    return out;
}

// The shadow pass: depth only, from the light.
@vertex
fn vs_shadow(v: VertexIn, i: InstanceIn) -> @builtin(position) vec4<f32> {
    let model = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    return camera.light_view_proj * model * vec4<f32>(v.position, 1.0);
}

// How much of the light reaches `world` (0: in shadow, 1: lit), percentage-closer filtered over
// (2r + 1)² taps.
fn lit_fraction(world: vec3<f32>, n: vec3<f32>) -> f32 {
    // A small offset along the normal keeps a surface from shadowing itself.
    let p = camera.light_view_proj * vec4<f32>(world + n * 0.003, 1.0);
    let ndc = p.xyz / p.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0 || ndc.z > 1.0) {
        return 1.0;
    }
    let texel = 1.0 / vec2<f32>(textureDimensions(shadow_map));
    let r = i32(camera.light_dir.w);
    var sum = 0.0;
    for (var x = -r; x <= r; x++) {
        for (var y = -r; y <= r; y++) {
            let offset = vec2<f32>(f32(x), f32(y)) * texel;
            sum += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + offset, ndc.z - 0.001);
        }
    }
    let taps = f32((2 * r + 1) * (2 * r + 1));
    return sum / taps;
}

// The light on a surface of `colour` and `roughness` at `world` with normal `n`, in two parts:
// what reaches it whatever the shadow (the sky/ground ambient and the fill from the eye) and
// what the shadow takes away (the window's light and its highlight).
struct Light {
    unshadowed: vec3<f32>,
    shadowed: vec3<f32>,
};

fn light_at(world: vec3<f32>, n: vec3<f32>, colour: vec3<f32>, roughness_in: f32) -> Light {
    let to_light = normalize(-camera.light_dir.xyz);
    let to_eye = normalize(camera.eye.xyz - world);
    let roughness = clamp(roughness_in, 0.02, 1.0);
    // Sky above, warm floor light below.
    let ambient = mix(vec3<f32>(0.30, 0.27, 0.24), vec3<f32>(0.42, 0.45, 0.52), n.z * 0.5 + 0.5);
    let key = max(dot(n, to_light), 0.0);
    let fill = max(dot(n, to_eye), 0.0);
    let sun = vec3<f32>(1.0, 0.97, 0.90);
    let half_vector = normalize(to_light + to_eye);
    let shininess = 2.0 / max(roughness * roughness * roughness * roughness, 1e-4) - 2.0;
    let highlight = pow(max(dot(n, half_vector), 0.0), min(shininess, 2048.0))
        * (1.0 - roughness) * 0.6;
    var out: Light;
    out.unshadowed = colour * (ambient + 0.15 * fill);
    out.shadowed = colour * (0.55 * key * sun) + highlight * sun;
    return out;
}

// Full quality: lit per pixel, the shadow filtered over (2r + 1)² taps.
@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let light = light_at(in.world, n, in.colour.rgb, in.material.x);
    let lit = lit_fraction(in.world, n);
    return vec4<f32>(light.unshadowed + light.shadowed * lit, in.colour.a);
}

// Fast quality (a CPU rasteriser): lit per vertex (Gouraud) and interpolated; per pixel only the
// shadow map's one tap, at the position in the light's (orthographic, so affine) clip space that
// the vertices give.
struct FastOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) unshadowed: vec3<f32>,
    @location(1) shadowed: vec3<f32>,
    // The shadow map's uv and depth.
    @location(2) shadow: vec3<f32>,
    @location(3) alpha: f32,
};

@vertex
fn vs_fast(v: VertexIn, i: InstanceIn) -> FastOut {
    let model = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let normal_matrix = mat3x3<f32>(i.n0.xyz, i.n1.xyz, i.n2.xyz);
    let world = (model * vec4<f32>(v.position, 1.0)).xyz;
    let n = normalize(normal_matrix * v.normal);
    let light = light_at(world, n, i.colour.rgb, i.material.x);
    let p = camera.light_view_proj * vec4<f32>(world + n * 0.003, 1.0);
    let ndc = p.xyz / p.w;
    var out: FastOut;
    out.clip = camera.view_proj * vec4<f32>(world, 1.0);
    out.unshadowed = light.unshadowed;
    out.shadowed = light.shadowed;
    out.shadow = vec3<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5, ndc.z - 0.001);
    out.alpha = i.colour.a;
    return out;
}

@fragment
fn fs_fast(in: FastOut) -> @location(0) vec4<f32> {
    let s = in.shadow;
    var lit = 1.0;
    if (s.x >= 0.0 && s.x <= 1.0 && s.y >= 0.0 && s.y <= 1.0 && s.z <= 1.0) {
        lit = textureSampleCompareLevel(shadow_map, shadow_sampler, s.xy, s.z);
    }
    return vec4<f32>(in.unshadowed + in.shadowed * lit, in.alpha);
}

// The fast quality's room background (drawn once per camera): fully lit.
@fragment
fn fs_fast_unshadowed(in: FastOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.unshadowed + in.shadowed, in.alpha);
}

// Blit of the offscreen image into egui's pass (a full-screen triangle over the callback rect).
// The image is rendered at the rect's size in pixels, so each pixel of the rect is one texel:
// loaded, not filtered (a CPU rasteriser pays dearly for filtering and for `pow`). Into egui's
// usual non-sRGB target the image is bound through a non-sRGB view: the bytes the scene pass
// encoded are copied as they are; into an sRGB target through its sRGB view (decoded, and the
// target encodes).

@group(0) @binding(0) var image: texture_2d<f32>;

struct BlitOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn blit_vs(@builtin(vertex_index) index: u32) -> BlitOut {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: BlitOut;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

fn blit_texel(in: BlitOut) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(image));
    let texel = clamp(vec2<i32>(in.uv * vec2<f32>(size)), vec2<i32>(0), size - vec2<i32>(1));
    return textureLoad(image, texel, 0);
}

@fragment
fn blit_fs(in: BlitOut) -> @location(0) vec4<f32> {
    return blit_texel(in);
}

// Into a non-sRGB target where the image has no non-sRGB view (OpenGL: no view formats): the
// texel is decoded on load, so it is encoded again here, per pixel.
@fragment
fn blit_encode_fs(in: BlitOut) -> @location(0) vec4<f32> {
    let c = blit_texel(in);
    let encoded = select(1.055 * pow(c.rgb, vec3<f32>(1.0 / 2.4)) - 0.055, c.rgb * 12.92, c.rgb <= vec3<f32>(0.0031308));
    return vec4<f32>(encoded, c.a);
}

// An opaque fill of the window's target: a panel's background without egui's blended
// fill (a CPU rasteriser draws it several times faster). Its colour comes as the draw's first
// instance, egui's sRGB-encoded bytes `r | g << 8 | b << 16`: no buffer to write, so each fill of
// a frame has its own colour.

struct FillOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec4<f32>,
};

fn fill_corner(index: u32) -> vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
}

// Into a non-sRGB target (egui's usual): the encoded values as they are.
@vertex
fn fill_vs(@builtin(vertex_index) index: u32, @builtin(instance_index) packed: u32) -> FillOut {
    var out: FillOut;
    out.clip = fill_corner(index);
    out.colour = vec4<f32>(unpack4x8unorm(packed).rgb, 1.0);
    return out;
}

// Into an sRGB target: decoded to linear (the target encodes them again), per vertex.
@vertex
fn fill_linear_vs(@builtin(vertex_index) index: u32, @builtin(instance_index) packed: u32) -> FillOut {
    let c = unpack4x8unorm(packed).rgb;
    var out: FillOut;
    out.clip = fill_corner(index);
    out.colour = vec4<f32>(select(pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c / 12.92, c <= vec3<f32>(0.04045)), 1.0);
    return out;
}

@fragment
fn fill_fs(in: FillOut) -> @location(0) vec4<f32> {
    return in.colour;
}
