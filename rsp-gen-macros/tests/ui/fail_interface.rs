mod robot {
    rsp_gen_macros::model!("tests/ui/graphs/small.json", model_interface = true);
}

fn main() {}
