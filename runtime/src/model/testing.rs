//! Random models for the runtime's own tests (the host's converter makes real ones).

use std::vec::Vec;

use super::{
    Activation, Arch, Blob, Conv, Dense, MAX_MAGNITUDE, MIN_SCALE, MfscParams, Network, Normaliser,
    Params, ShapeParams, Windows, encode,
};
use crate::phones::PHONE_NAMES;
use crate::quant::Requantizer;

pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> u32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) as u32
    }
    /// Uniform in [-1, 1).
    pub fn unit(&mut self) -> f32 {
        self.next() as f32 / (1u64 << 30) as f32 - 1.0
    }
}

/// One layer's storage.
#[derive(Clone)]
pub struct Store {
    pub weights: Vec<u8>,
    pub bias: Vec<u8>,
    pub scale: Vec<u8>,
    pub requant: Vec<u8>,
    pub table: Vec<u8>,
    pub int8: bool,
}

impl Store {
    fn random(rng: &mut Lcg, fan_in: usize, outputs: usize, int8: bool, tanh: bool) -> Store {
        let f = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        if !int8 {
            let a = 1.5 / (fan_in as f32).sqrt();
            let w: Vec<f32> = (0..fan_in * outputs).map(|_| a * rng.unit()).collect();
            let b: Vec<f32> = (0..outputs).map(|_| 0.1 * rng.unit()).collect();
            return Store {
                weights: f(&w),
                bias: f(&b),
                scale: vec![],
                requant: vec![],
                table: vec![],
                int8,
            };
        }
        let weights = (0..fan_in * outputs)
            .map(|_| ((rng.next() % 255) as i32 - 127) as i8 as u8)
            .collect();
        let bias = (0..outputs)
            .flat_map(|_| ((rng.next() % 20001) as i32 - 10000).to_le_bytes())
            .collect();
        let m = 0.008 / (fan_in as f64).sqrt();
        let mut requant = Vec::new();
        for o in 0..outputs {
            let r = Requantizer::from_real(m * (1.0 + 0.01 * o as f64)).unwrap();
            requant.extend(r.multiplier.to_le_bytes());
            requant.push(r.shift);
        }
        let table = if tanh {
            (0..256)
                .map(|i| (127.0 * ((i as f64 - 128.0) * 0.025).tanh()).round() as i8 as u8)
                .collect()
        } else {
            vec![]
        };
        Store {
            weights,
            bias,
            scale: f(&(0..outputs)
                .map(|o| 1e-4 * (1 + o % 3) as f32)
                .collect::<Vec<_>>()),
            requant: if tanh { requant } else { vec![] },
            table,
            int8,
        }
    }

    pub fn params(&self) -> Params<'_> {
        if self.int8 {
            Params::Int8 {
                weights: &self.weights,
                bias: &self.bias,
                scale: &self.scale,
                requant: &self.requant,
                table: &self.table,
            }
        } else {
            Params::F32 {
                weights: &self.weights,
                bias: &self.bias,
            }
        }
    }
}

/// A small random model at 16 kHz, 25 fps, r = 4: windows 12 / 5 / 3, k = 4; text 16, 8;
/// convolutions 4 × 7 (pool 4/2), 6 × 5 (pool 2/2); speech dense 10.
pub struct TestModel {
    pub arch: Arch,
    pub int8: bool,
    pub mean: Vec<u8>,
    pub std: Vec<u8>,
    pub shape_mean: Vec<u8>,
    pub basis: Vec<u8>,
    pub phones: std::string::String,
    pub text: Vec<(u32, u32, Store)>,
    pub conv: Vec<(u32, u32, u32, u16, u16, u16, Store)>,
    pub speech: Vec<(u32, u32, Store)>,
    pub output: (u32, u32, Store),
    pub windows: Windows,
}

pub const K: usize = 4;

impl TestModel {
    pub fn new(arch: Arch, int8: bool, seed: u64) -> TestModel {
        TestModel::with_windows(arch, int8, seed, Windows::centred(12, 5, 3, 4))
    }

    /// The same kind of model for other windows (layer sizes follow them).
    pub fn with_windows(arch: Arch, int8: bool, seed: u64, windows: Windows) -> TestModel {
        let mut rng = Lcg(seed);
        let f = |v: Vec<f32>| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let (rows, kp, kv) = (
            u32::from(windows.audio),
            usize::from(windows.phones),
            u32::from(windows.output),
        );
        let bands = 40;
        let mean = f((0..bands).map(|b| -8.0 + 0.1 * b as f32).collect());
        let std = f((0..bands).map(|b| 2.0 + 0.01 * b as f32).collect());
        let shape_mean = f((0..72).map(|i| 40.0 + i as f32).collect());
        let basis = f((0..K * 72).map(|_| 0.2 * rng.unit()).collect());
        let mut text = Vec::new();
        let mut width = 0;
        if arch.uses_phones() {
            let mut d = kp * 41;
            for h in [16u32, 8] {
                text.push((
                    d as u32,
                    h,
                    Store::random(&mut rng, d, h as usize, int8, true),
                ));
                d = h as usize;
            }
            width += d;
        }
        let mut conv = Vec::new();
        let mut speech = Vec::new();
        if arch.uses_audio() {
            conv.push((
                rows,
                40,
                4,
                7,
                4,
                2,
                Store::random(&mut rng, rows as usize * 7, 4, int8, true),
            ));
            conv.push((
                4,
                16,
                6,
                5,
                2,
                2,
                Store::random(&mut rng, 4 * 5, 6, int8, true),
            ));
            speech.push((36, 10, Store::random(&mut rng, 36, 10, int8, true)));
            width += 10;
        }
        let out = kv * K as u32;
        let output = (
            width as u32,
            out,
            Store::random(&mut rng, width, out as usize, int8, false),
        );
        TestModel {
            arch,
            int8,
            mean,
            std,
            shape_mean,
            basis,
            phones: PHONE_NAMES.join(" "),
            text,
            conv,
            speech,
            output,
            windows,
        }
    }

    pub fn blob(&self) -> Blob<'_> {
        fn dense(l: &(u32, u32, Store), activation: Activation) -> Dense<'_> {
            Dense {
                inputs: l.0,
                outputs: l.1,
                activation,
                params: l.2.params(),
            }
        }
        Blob {
            name: "test",
            preset: "test",
            provenance: "random weights",
            mfsc: MfscParams::from(crate::mfsc::MfscConfig::grid(16_000)),
            zscore: Normaliser {
                mean: &self.mean,
                std: &self.std,
            },
            windows: self.windows,
            phones: &self.phones,
            landmarks: 36,
            shape: ShapeParams {
                frame_px: 150.0,
                components: K as u16,
                mean: &self.shape_mean,
                basis: &self.basis,
            },
            network: Network {
                arch: self.arch,
                audio_inv_scale: if self.int8 { 40.0 } else { 1.0 },
                text: self
                    .text
                    .iter()
                    .map(|l| dense(l, Activation::Tanh))
                    .collect(),
                conv: self
                    .conv
                    .iter()
                    .map(|(c, l, f, k, p, s, st)| Conv {
                        channels: *c,
                        length: *l,
                        filters: *f,
                        kernel: *k,
                        pool: *p,
                        stride: *s,
                        activation: Activation::Tanh,
                        params: st.params(),
                    })
                    .collect(),
                speech: self
                    .speech
                    .iter()
                    .map(|l| dense(l, Activation::Tanh))
                    .collect(),
                output: dense(&self.output, Activation::Linear),
            },
        }
    }

    pub fn bytes(&self) -> Vec<u8> {
        encode_vec(&self.blob())
    }

    /// The same model with every stored number at the loader's limits, signs at random:
    /// floats ±[`MAX_MAGNITUDE`], deviations [`MIN_SCALE`], int8 weights ±127, accumulator scales
    /// ±[`MAX_MAGNITUDE`] and biases as large as the overflow check allows. Encode
    /// [`TestModel::extreme_blob`], which also puts the frame and input scale at their limits.
    pub fn at_the_limits(mut self, seed: u64) -> TestModel {
        let mut rng = Lcg(seed);
        let mut sign = move || {
            if rng.next().is_multiple_of(2) {
                1.0f32
            } else {
                -1.0
            }
        };
        let floats = |v: &mut Vec<u8>, magnitude: f32, sign: &mut dyn FnMut() -> f32| {
            for c in v.chunks_exact_mut(4) {
                c.copy_from_slice(&(magnitude * sign()).to_le_bytes());
            }
        };
        floats(&mut self.mean, MAX_MAGNITUDE, &mut sign);
        floats(&mut self.std, MIN_SCALE, &mut || 1.0);
        floats(&mut self.shape_mean, MAX_MAGNITUDE, &mut sign);
        floats(&mut self.basis, MAX_MAGNITUDE, &mut sign);
        let stores = self
            .text
            .iter_mut()
            .map(|l| &mut l.2)
            .chain(self.conv.iter_mut().map(|c| &mut c.6))
            .chain(self.speech.iter_mut().map(|l| &mut l.2))
            .chain(core::iter::once(&mut self.output.2));
        for st in stores {
            if st.int8 {
                let outputs = st.bias.len() / 4;
                let fan_in = (st.weights.len() / outputs) as i64;
                for w in st.weights.iter_mut() {
                    *w = if sign() > 0.0 { 127 } else { (-127i8) as u8 };
                }
                let most = (i64::from(i32::MAX) - 1 - 127 * 127 * fan_in) as i32;
                for b in st.bias.chunks_exact_mut(4) {
                    let v = if sign() > 0.0 { most } else { -most };
                    b.copy_from_slice(&v.to_le_bytes());
                }
                floats(&mut st.scale, MAX_MAGNITUDE, &mut sign);
            } else {
                floats(&mut st.weights, MAX_MAGNITUDE, &mut sign);
                floats(&mut st.bias, MAX_MAGNITUDE, &mut sign);
            }
        }
        self
    }

    /// [`TestModel::blob`] with the shape frame at [`MIN_SCALE`] and, for int8, the audio input
    /// scale at [`MAX_MAGNITUDE`] (with [`TestModel::at_the_limits`], every value at a limit).
    pub fn extreme_blob(&self) -> Blob<'_> {
        let mut b = self.blob();
        b.shape.frame_px = MIN_SCALE;
        if self.int8 {
            b.network.audio_inv_scale = MAX_MAGNITUDE;
        }
        b
    }
}

pub fn encode_vec(blob: &Blob<'_>) -> Vec<u8> {
    let mut buf = vec![0u8; 1 << 20];
    let n = encode(blob, &mut buf).unwrap();
    buf.truncate(n);
    buf
}
