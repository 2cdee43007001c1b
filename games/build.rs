//! The translation files (`assets/locales/`) are compiled into the crate with `include_str!`,
//! from outside its folder: this tells cargo to rebuild the crate when one of them changes (it
//! did not, for files there, with only the compiler's record of what it included).

fn main() {
    println!("cargo::rerun-if-changed=../assets/locales");
}
