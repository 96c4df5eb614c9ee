#[allow(dead_code)]
mod common;
use rasterops::raster::Interpolation;
use rasterops::texture::Sampler;
fn main() {
    let tex = common::checker(512, 32);
    for _ in 0..3 {
        let _ = common::draw_floor(256, 256, &tex, &Sampler::default(), Interpolation::Perspective);
    }
}
