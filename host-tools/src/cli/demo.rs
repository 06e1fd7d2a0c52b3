//! `speechface demo`: the shipped multimodal model on the bundled real clip.

use std::path::PathBuf;

use super::CliError;
use crate::animate::demo;

/// The flags of `speechface demo`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct DemoArgs {
    /// Where to write the outputs.
    #[arg(long, default_value = "speechface-demo")]
    pub out: PathBuf,
}

impl DemoArgs {
    /// Runs the demo into `--out` and prints what it made and how to look at it.
    pub fn run(self) -> Result<(), CliError> {
        println!("speechface demo: \"{}\"", demo::SENTENCE);
        println!(
            "(CMU ARCTIC a0009 with its phone labels, through the shipped model {})\n",
            demo::MODEL_NAME
        );
        let o = demo::run(&self.out, true)?;
        print!("{}", o.summary());
        if let Some(gif) = &o.gif {
            println!(
                "\nOpen the animation in a browser or image viewer (e.g. `xdg-open {}`); \
                 pca.png shows the shape parameters and the lip gap with the phones.",
                gif.display()
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    #[test]
    fn out_defaults_to_speechface_demo() {
        assert_eq!(
            parse(&["demo"]).unwrap(),
            Command::Demo(DemoArgs {
                out: "speechface-demo".into()
            })
        );
        assert_eq!(
            parse(&["demo", "--out", "D"]).unwrap(),
            Command::Demo(DemoArgs { out: "D".into() })
        );
        let e = parse(&["demo", "D"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::UnknownArgument);
    }
}
