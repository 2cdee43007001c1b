//! How much the renderer spends on a frame: multisampling, the shadow map's size and its filter.
//! A GPU draws [`RenderQuality::Full`] in well under a millisecond; a CPU rasteriser (Mesa's
//! lavapipe: CI, a clinic's PC without a GPU) spends most of a frame on the samples and the
//! shadow taps of every pixel, so it gets [`RenderQuality::Fast`] unless asked otherwise
//! (BENCHMARKS.md, "The patient's world": the replay's and the window's cost of each).

/// The scene renderer's quality: what it draws is the same (every item, lit and shadowed); how
/// smooth the edges and the shadows' borders are differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum RenderQuality {
    /// Full on a GPU, Fast on a CPU rasteriser (lavapipe/llvmpipe, SwiftShader).
    #[default]
    Auto,
    /// 4× MSAA, a 2048² shadow map, 3 × 3 percentage-closer filtering (9 taps).
    Full,
    /// No multisampling, lit per vertex, a 512² shadow map with one bilinear comparison tap,
    /// and the room (which casts no shadow) drawn once per camera into a background the frames
    /// start from: the room receives no shadow from the moving items.
    Fast,
}

impl RenderQuality {
    /// The quality to draw with on an adapter of `device_type` (resolves [`Self::Auto`]).
    pub fn resolve(self, device_type: wgpu::DeviceType) -> Self {
        match self {
            Self::Auto if device_type == wgpu::DeviceType::Cpu => Self::Fast,
            Self::Auto => Self::Full,
            other => other,
        }
    }

    /// Samples per pixel of the scene's colour and depth (MSAA, resolved into the image).
    pub fn samples(self) -> u32 {
        match self {
            Self::Fast => 1,
            Self::Auto | Self::Full => 4,
        }
    }

    /// The shadow map's side, pixels (over the room's ~5 m: ~2.5 mm per texel at 2048).
    pub fn shadow_size(self) -> u32 {
        match self {
            Self::Fast => 512,
            Self::Auto | Self::Full => 2048,
        }
    }

    /// The shadow filter's reach in texels: taps over (2r + 1)² texels (0: a single tap, which
    /// the linear comparison sampler still blends over 2 × 2 texels).
    pub fn shadow_filter_radius(self) -> u32 {
        match self {
            Self::Fast => 0,
            Self::Auto | Self::Full => 1,
        }
    }

    /// How far a round item's outline may stray from its circle on the screen, pixels: the
    /// meshes are divided no finer than that ([`super::MeshKind`]). Fast half a pixel: without
    /// multisampling an edge already falls on the pixel grid, up to half a pixel off. Full a
    /// fifth of a pixel, below what 4× MSAA's edges show.
    pub fn outline_error_px(self) -> f64 {
        match self {
            Self::Fast => 0.5,
            Self::Auto | Self::Full => 0.2,
        }
    }

    /// Its name on the command line and in logs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Full => "full",
            Self::Fast => "fast",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_is_fast_only_on_a_cpu_rasteriser() {
        assert_eq!(
            RenderQuality::Auto.resolve(wgpu::DeviceType::Cpu),
            RenderQuality::Fast
        );
        for gpu in [
            wgpu::DeviceType::DiscreteGpu,
            wgpu::DeviceType::IntegratedGpu,
            wgpu::DeviceType::VirtualGpu,
            wgpu::DeviceType::Other,
        ] {
            assert_eq!(RenderQuality::Auto.resolve(gpu), RenderQuality::Full);
        }
        // An explicit choice stands on any adapter.
        assert_eq!(
            RenderQuality::Full.resolve(wgpu::DeviceType::Cpu),
            RenderQuality::Full
        );
        assert_eq!(
            RenderQuality::Fast.resolve(wgpu::DeviceType::DiscreteGpu),
            RenderQuality::Fast
        );
        assert_eq!(RenderQuality::Fast.samples(), 1);
        assert_eq!(RenderQuality::Full.samples(), 4);
    }
}
