//! Signed models: `speechface keygen`, `sign` and `verify`.
//!
//! A key pair is two text files: `NAME.secret`, `ed25519-secret-seed ` and 64 hexadecimal
//! digits (keep it to yourself; written readable by its owner only), and `NAME.public`, 64
//! hexadecimal digits (give it to the devices, e.g. as a `[u8; 32]` in the firmware). [`sign`] sets the header's [`FLAG_SIGNED`] and appends the signature of header and
//! payload; the device checks it with `Model::from_bytes_signed(bytes, &public_key)`. See
//! `speechface::model`'s "Signed models".

use std::path::{Path, PathBuf};

use ed25519_compact::{KeyPair, PublicKey, Seed};
use speechface::model::{self, FLAG_SIGNED, Model, PUBLIC_KEY_LEN};

use crate::Error;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_owned(),
        source,
    }
}

fn bad_key(path: &Path, message: impl Into<String>) -> Error {
    Error::Output {
        path: path.to_owned(),
        message: message.into(),
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// What starts a secret key file.
const SECRET_TAG: &str = "ed25519-secret-seed";

/// 32 bytes from a key file's 64 hexadecimal digits (surrounding white space allowed), after
/// [`SECRET_TAG`] for a secret key.
fn read_key(path: &Path, what: &str) -> Result<[u8; 32], Error> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let secret = what == "a secret key";
    let t = match (text.trim().strip_prefix(SECRET_TAG), secret) {
        (Some(hex), true) => hex.trim(),
        (None, false) => text.trim(),
        (Some(_), false) => {
            return Err(bad_key(
                path,
                "this is a secret key, not a public one: give devices NAME.public, never NAME.secret",
            ));
        }
        (None, true) => {
            return Err(bad_key(
                path,
                "not a secret key (it lacks `ed25519-secret-seed`): sign with the NAME.secret that \
                 `speechface keygen` wrote, not NAME.public",
            ));
        }
    };
    let usage = || {
        bad_key(
            path,
            format!("not {what}: expected 64 hexadecimal digits, as `speechface keygen` writes"),
        )
    };
    if t.len() != 64 || !t.is_ascii() {
        return Err(usage());
    }
    let mut key = [0u8; 32];
    for (i, b) in key.iter_mut().enumerate() {
        *b = u8::from_str_radix(&t[2 * i..2 * i + 2], 16).map_err(|_| usage())?;
    }
    Ok(key)
}

/// Reads a public key file (`NAME.public`).
pub fn read_public_key(path: &Path) -> Result<[u8; PUBLIC_KEY_LEN], Error> {
    read_key(path, "a public key")
}

fn key_pair(path: &Path) -> Result<KeyPair, Error> {
    let seed = read_key(path, "a secret key")?;
    KeyPair::try_from_seed(Seed::new(seed))
        .map_err(|_| bad_key(path, "not a usable secret key (an all-zero seed)"))
}

/// Writes a new key pair, `NAME.secret` and `NAME.public`, for `out` = `NAME` (neither may
/// exist). Returns the two paths.
pub fn keygen(out: &Path) -> Result<(PathBuf, PathBuf), Error> {
    let secret = out.with_extension("secret");
    let public = out.with_extension("public");
    for p in [&secret, &public] {
        if p.exists() {
            return Err(bad_key(
                p,
                "exists: keys are never overwritten; choose another name",
            ));
        }
    }
    let kp = KeyPair::generate();
    let mut opts = std::fs::OpenOptions::new();
    opts.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut opts, 0o600);
    let mut f = opts.open(&secret).map_err(io(&secret))?;
    let line = format!("{SECRET_TAG} {}\n", hex(kp.sk.seed().as_ref()));
    std::io::Write::write_all(&mut f, line.as_bytes()).map_err(io(&secret))?;
    std::fs::write(&public, format!("{}\n", hex(kp.pk.as_ref()))).map_err(io(&public))?;
    Ok((secret, public))
}

/// The bytes of `model` (a model file, signed or not) signed with the secret key in `key`: the
/// model must load; an earlier signature is replaced.
pub fn sign(model: &[u8], model_path: &Path, key: &Path) -> Result<Vec<u8>, Error> {
    let runtime = |source| Error::Runtime {
        path: model_path.to_owned(),
        source,
    };
    Model::from_bytes(model).map_err(runtime)?;
    let kp = key_pair(key)?;
    let (unsigned, _) = model::split(model).map_err(runtime)?;
    let mut out = unsigned.to_vec();
    let flags = u16::from_le_bytes([out[6], out[7]]) | FLAG_SIGNED;
    out[6..8].copy_from_slice(&flags.to_le_bytes());
    let signature = kp.sk.sign(&out, None);
    out.extend_from_slice(signature.as_ref());
    // What a device will do with it.
    Model::from_bytes_signed(&out, &kp.pk).map_err(runtime)?;
    Ok(out)
}

/// Checks that `model` is signed with the public key in `key` and loads; returns the key in
/// hexadecimal.
pub fn verify(model: &[u8], model_path: &Path, key: &Path) -> Result<String, Error> {
    let pk = read_public_key(key)?;
    Model::from_bytes_signed(model, &pk).map_err(|source| Error::Runtime {
        path: model_path.to_owned(),
        source,
    })?;
    Ok(hex(PublicKey::new(pk).as_ref()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_files::tmp_path as tmp;

    fn shipped() -> Vec<u8> {
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/tiny-audio.sfm"))
            .unwrap()
    }

    #[test]
    fn keygen_sign_verify_and_a_tampered_file() {
        let dir = tmp("signing");
        std::fs::create_dir_all(&*dir).unwrap();
        let (secret, public) = keygen(&dir.join("maker")).unwrap();
        assert!(keygen(&dir.join("maker")).is_err(), "never overwrites");
        let (_, other) = keygen(&dir.join("other")).unwrap();
        let plain = shipped();
        let m = Path::new("tiny-audio.sfm");
        let signed = sign(&plain, m, &secret).unwrap();
        assert_eq!(signed.len(), plain.len() + 64);
        verify(&signed, m, &public).unwrap();
        // Signing again replaces the signature; the plain file still loads everywhere.
        assert_eq!(
            sign(&signed, m, &secret).unwrap(),
            signed,
            "Ed25519 is deterministic"
        );
        assert!(Model::from_bytes(&signed).is_ok());
        let e = verify(&plain, m, &public).unwrap_err();
        assert!(e.to_string().contains("not signed"), "{e}");
        let e = verify(&signed, m, &other).unwrap_err();
        assert!(e.to_string().contains("does not match"), "{e}");
        // A weight changed and the checksum repaired: the checksum passes, the signature fails.
        let mut evil = signed.clone();
        let n = evil.len() - 64;
        evil[n - 100] ^= 0x10;
        let crc = speechface::crc32(&evil[16..n]);
        evil[12..16].copy_from_slice(&crc.to_le_bytes());
        assert!(Model::from_bytes(&evil).is_ok());
        let e = verify(&evil, m, &public).unwrap_err();
        assert!(e.to_string().contains("does not match"), "{e}");
        // Bad key files are named.
        let junk = dir.join("junk.public");
        std::fs::write(&junk, "xyz\n").unwrap();
        let e = verify(&signed, m, &junk).unwrap_err();
        assert!(e.to_string().contains("junk.public"), "{e}");
        let e = sign(&plain, m, &public).unwrap_err();
        assert!(e.to_string().contains("not a secret key"), "{e}");
        let e = verify(&signed, m, &secret).unwrap_err();
        assert!(e.to_string().contains("never NAME.secret"), "{e}");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&secret).unwrap().permissions().mode();
            assert_eq!(mode & 0o077, 0, "the secret key is its owner's only");
        }
        assert!(sign(b"SFMD", m, &secret).is_err(), "only models are signed");
    }
}
