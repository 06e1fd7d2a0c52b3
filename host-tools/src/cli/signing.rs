//! `speechface keygen`, `sign` and `verify`: Ed25519 signatures of model files.

use std::path::PathBuf;

use super::{CliError, write_file};
use crate::convert::{runtime, signing};

/// The flags of `speechface keygen`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct KeygenArgs {
    /// NAME: writes NAME.secret and NAME.public (never over existing files).
    #[arg(long)]
    pub out: PathBuf,
}

impl KeygenArgs {
    /// Writes a new key pair and prints where.
    pub fn run(self) -> Result<(), CliError> {
        let (secret, public) = signing::keygen(&self.out)?;
        println!(
            "wrote {} (keep it to yourself) and {} (for the devices)",
            secret.display(),
            public.display()
        );
        Ok(())
    }
}

/// The flags of `speechface sign`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct SignArgs {
    /// The model file (.sfm), signed or not (an earlier signature is replaced).
    pub model: PathBuf,
    /// The secret key (`keygen`'s NAME.secret).
    #[arg(long)]
    pub key: PathBuf,
    /// The signed model file.
    #[arg(long)]
    pub out: PathBuf,
}

impl SignArgs {
    /// Writes the model signed with the key.
    pub fn run(self) -> Result<(), CliError> {
        let bytes = runtime::read_model(&self.model)?;
        let signed = signing::sign(&bytes, &self.model, &self.key)?;
        write_file(&self.out, signed)?;
        println!(
            "wrote {} (signed with {})",
            self.out.display(),
            self.key.display()
        );
        Ok(())
    }
}

/// The flags of `speechface verify`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct VerifyArgs {
    /// The model file (.sfm).
    pub model: PathBuf,
    /// The public key (`keygen`'s NAME.public).
    #[arg(long)]
    pub public_key: PathBuf,
}

impl VerifyArgs {
    /// Checks the model's signature and prints the key it was made with; fails when it is
    /// missing or does not match.
    pub fn run(self) -> Result<(), CliError> {
        let bytes = runtime::read_model(&self.model)?;
        let key = signing::verify(&bytes, &self.model, &self.public_key)?;
        println!("{}: signed with the key {key}", self.model.display());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    #[test]
    fn flags() {
        assert_eq!(
            parse(&["keygen", "--out", "k"]).unwrap(),
            Command::Keygen(KeygenArgs { out: "k".into() })
        );
        assert_eq!(
            parse(&["sign", "m.sfm", "--key", "k.secret", "--out", "s.sfm"]).unwrap(),
            Command::Sign(SignArgs {
                model: "m.sfm".into(),
                key: "k.secret".into(),
                out: "s.sfm".into(),
            })
        );
        assert_eq!(
            parse(&["verify", "s.sfm", "--public-key", "k.public"]).unwrap(),
            Command::Verify(VerifyArgs {
                model: "s.sfm".into(),
                public_key: "k.public".into(),
            })
        );
        let e = parse(&["verify", "s.sfm", "--key", "k.public"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::UnknownArgument);
        let e = parse(&["keygen"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::MissingRequiredArgument);
    }
}
