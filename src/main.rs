fn main() {
    println!("quicksand {}", env!("CARGO_PKG_VERSION"));
}
