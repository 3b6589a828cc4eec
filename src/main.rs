fn main() {
    println!("hinfgen {}", env!("CARGO_PKG_VERSION"));
}
